// End-to-end tests of the `talon` program: output format, round trips and error handling.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_run.h"
#include "talon/core/file_io.h"
#include "talon/core/paths.h"
#include "talon/learn/prior.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

namespace {

using talon::test::CliRun;
using talon::test::countLines;
using talon::test::inTemp;
using talon::test::TempDir;

CliRun run(const std::string& args) {
  return talon::test::runTalon(args);
}

TEST(Cli, IkThenFkRoundTrips) {
  const CliRun ik = run("robot ik --point 0.01,-0.02,-0.15");
  ASSERT_EQ(ik.exit_code, 0) << ik.out;
  const auto j = nlohmann::json::parse(ik.out);
  ASSERT_TRUE(j["feasible"].get<bool>());
  ASSERT_EQ(j["joints"].size(), 3u);
  const std::string joints = std::to_string(j["joints"][0].get<double>()) + "," +
                             std::to_string(j["joints"][1].get<double>()) + "," +
                             std::to_string(j["joints"][2].get<double>());
  // std::to_string keeps 6 decimals: the round trip agrees to ~1e-6 rad * 0.3 m/rad.
  const CliRun fk = run("robot fk --joints " + joints);
  ASSERT_EQ(fk.exit_code, 0) << fk.out;
  const auto p = nlohmann::json::parse(fk.out);
  EXPECT_TRUE(p["feasible"].get<bool>());
  EXPECT_NEAR(p["point"][0].get<double>(), 0.01, 1e-5);
  EXPECT_NEAR(p["point"][1].get<double>(), -0.02, 1e-5);
  EXPECT_NEAR(p["point"][2].get<double>(), -0.15, 1e-5);
}

TEST(Cli, UnreachablePointIsReportedNotAnError) {
  const CliRun ik = run("robot ik --point 0,0,-0.5");
  EXPECT_EQ(ik.exit_code, 0) << ik.out;
  const auto j = nlohmann::json::parse(ik.out);
  EXPECT_FALSE(j["feasible"].get<bool>());
  EXPECT_TRUE(j["joints"].is_null());
}

TEST(Cli, BadInputGivesOneLineErrorAndNonZeroExit) {
  const char* bad[] = {"robot ik --point 1,2",
                       "robot ik --point 1,2,abc",
                       "robot ik --point nan,0,-0.1",
                       "robot ik --point 1,,2",
                       "robot fk --joints inf,0,0",
                       "robot ik",
                       "robot ik --point 0,0,-0.1 --robot /nonexistent.yaml"};
  for (const char* args : bad) {
    const CliRun r = run(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(countLines(r.out), 1) << args << ": " << r.out;
  }
  const CliRun not_a_number = run("robot ik --point nan,0,-0.1");
  EXPECT_NE(not_a_number.out.find("--point"), std::string::npos) << not_a_number.out;
}

TEST(Cli, MalformedRobotFileNamesTheFile) {
  const TempDir tmp;
  const std::string path = tmp.file("bad_robot.yaml");
  std::ofstream(path) << "delta:\n  forearm_m: zero\n";
  const CliRun r = run("robot ik --point 0,0,-0.1 --robot " + path);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(countLines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find(path + ": delta.forearm_m"), std::string::npos) << r.out;
}

TEST(Cli, VersionAndHelp) {
  const CliRun v = run("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("talon ", 0), 0u) << v.out;
  for (const char* args : {"--help", "robot --help", "robot ik --help", "robot fk --help"}) {
    const CliRun h = run(args);
    EXPECT_EQ(h.exit_code, 0) << args;
    EXPECT_NE(h.out.find("Usage"), std::string::npos) << args;
  }
}

// Issue 22, first use: "talon plna" said only "A subcommand is required".
TEST(Cli, AMistypedCommandIsNamedWithTheNearestOnes) {
  const struct {
    const char* args;
    const char* expected;
  } cases[] = {
      {"plna", "'plna' is not a command of talon; did you mean 'plan'?"},
      {"simulat t.json", "did you mean 'simulate'?"},
      {"experiment landscap",
       "'landscap' is not a command of talon experiment; did you mean "
       "'landscape'?"},
      {"xyzzy", "(its commands: plan, simulate,"},
      {"sim", "talon sim needs a command: export-mjcf"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_EQ(countLines(r.out), 1) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.expected), std::string::npos) << c.args << ": " << r.out;
  }
  // Options and help still reach the parser.
  EXPECT_EQ(run("sim --help").exit_code, 0);
  EXPECT_EQ(run("--version").exit_code, 0);
}

}  // namespace

namespace {

TEST(CliPlan, WritesTheTrajectoryFile) {
  const TempDir tmp;
  const std::string out = tmp.file("plan.json");
  const CliRun r = run("plan --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  for (const char* key :
       {"condition", "grasp_point_W", "z", "durations", "grasp_time", "objective", "passed",
        "terms", "grasp_errors", "status", "iterations", "solve_ms", "init_ms", "samples"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["z"].size(), 36u);
  EXPECT_EQ(j["condition"].size(), 6u);
  EXPECT_TRUE(j["passed"].get<bool>());
  // Within the per-call budget tau_iter (60 iterations).
  EXPECT_TRUE(j["status"] == "converged" || j["status"] == "iteration_limit") << j["status"];
  EXPECT_LE(j["iterations"].get<int>(), 60);
  const auto& s = j["samples"];
  for (const char* key : {"t", "p_b", "v_b", "a_b", "j_b", "ep_D", "ev_D", "p_e_W"})
    EXPECT_TRUE(s.contains(key)) << key;
  // 100 Hz over the whole duration.
  const double duration = j["durations"][0].get<double>() + j["durations"][1].get<double>() +
                          j["durations"][2].get<double>() + j["durations"][3].get<double>() +
                          j["durations"][4].get<double>() + j["durations"][5].get<double>();
  EXPECT_NEAR(s["t"][1].get<double>() - s["t"][0].get<double>(), 0.01, 1e-12);
  EXPECT_NEAR(static_cast<double>(s["t"].size()), std::floor(duration * 100) + 1, 1.0);
  // Re-planning from the written trajectory as initialization converges at once.
  const CliRun again =
      run("plan --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --init " + out + " --out " + out + ".2");
  EXPECT_EQ(again.exit_code, 0) << again.out;
}

// Issue 22, first use: an edited trajectory could not be flown (its samples disagree with z and
// `plan` always optimized). `plan --init FILE --no-optimize` writes that z as it is, with its
// objective and inspection, marked not_optimized, and `simulate` flies it.
TEST(CliPlan, NoOptimizeWritesAnEditedTrajectoryAsItIs) {
  const TempDir tmp;
  const std::string c = "--condition -1.5,0.2,0.5,1.5,-0.3,0.4";
  ASSERT_EQ(run("plan " + c + " --out " + tmp.file("plan.json")).exit_code, 0);
  std::ifstream in(tmp.file("plan.json"));
  nlohmann::json j = nlohmann::json::parse(in);
  std::vector<double> z = j["z"].get<std::vector<double>>();
  z[0] += 0.05;  // the first waypoint 5 cm along x
  std::ofstream(tmp.file("edited.json")) << nlohmann::json{{"z", z}}.dump();
  const CliRun r = run("plan " + c + " --init " + tmp.file("edited.json") +
                       " --no-optimize --out " + tmp.file("e.json"));
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out;  // usable or not, it is written
  std::ifstream back_in(tmp.file("e.json"));
  const nlohmann::json e = nlohmann::json::parse(back_in);
  EXPECT_EQ(e["status"], "not_optimized");
  EXPECT_EQ(e["iterations"].get<int>(), 0);
  EXPECT_EQ(e["z"].get<std::vector<double>>(), z);  // exactly the given z
  EXPECT_GT(e["objective"].get<double>(), 0.0);
  const CliRun flown = run("simulate " + tmp.file("e.json") + " --out " + tmp.file("o.json"));
  EXPECT_EQ(flown.exit_code, 0) << flown.out;
  // Without --no-optimize the same file is optimized (away from the edit); with --deploy the
  // flag is refused.
  const CliRun optimized =
      run("plan " + c + " --init " + tmp.file("edited.json") + " --out " + tmp.file("o2.json"));
  ASSERT_EQ(optimized.exit_code, 0) << optimized.out;
  std::ifstream o2(tmp.file("o2.json"));
  EXPECT_NE(nlohmann::json::parse(o2)["status"], "not_optimized");
  EXPECT_EQ(run("plan " + c + " --deploy --no-optimize --out " + tmp.file("d.json")).exit_code, 2);
}

TEST(CliPlan, BadInputIsAClearError) {
  const char* bad[] = {
      "plan --scene /nonexistent.yaml --condition -1.5,0,0.5,1.5,0,0.5 --out @/x.json",
      "plan --start 0,0,0.5 --end 1.5,0,1.3 --out @/x.json",  // start inside the table
      "plan --condition nan,0,0.5,1.5,0,0.5 --out @/x.json",
      "plan --start 1,2,3 --out @/x.json",
      "plan --condition 1,2,3 --out @/x.json",
      "plan --condition -1.5,0,0.5,1.5,0,0.5 --init /nonexistent.json --out @/x.json"};
  const TempDir tmp;
  for (const char* args : bad) {
    const CliRun r = run(inTemp(args, tmp));
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(countLines(r.out), 1) << args << ": " << r.out;
  }
  EXPECT_NE(run(inTemp(bad[1], tmp)).out.find("start is inside an obstacle"), std::string::npos);
}

// Issue 23: --task throw plans a release into the basket its condition places (x and y
// offsets after the start and end) and flies it; the outcome names the throw's events and the
// file carries the basket.
TEST(CliPlan, TheThrowTaskPlansAndFlies) {
  const TempDir tmp;
  const std::string out = tmp.file("throw.json");
  const CliRun r = run(
      "plan --task throw --init prior --condition -2.5,0.3,1.5,1.5,-0.5,1.5,0.1,-0.1 --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["passed"].get<bool>());
  EXPECT_TRUE(j["terms"].contains("throw_landing")) << j["terms"].dump();
  ASSERT_EQ(j["task_boxes"].size(), 5u);  // the floor and four walls
  const CliRun flown = run("simulate --task throw " + out + " --seed 1 --out " + out + ".o.json");
  ASSERT_EQ(flown.exit_code, 0) << flown.out;
  std::ifstream in2(out + ".o.json");
  const auto o = nlohmann::json::parse(in2);
  EXPECT_EQ(o["task"], "throw");
  for (const char* event : {"release", "entry", "retention"})
    EXPECT_TRUE(o.contains(event)) << o.dump();
  EXPECT_FALSE(o.contains("contact"));
  const CliRun off = run(
      inTemp("plan --task throw --condition -2.5,0.3,1.5,1.5,-0.5,1.5,0.5,0 --out @/x.json", tmp));
  EXPECT_NE(off.exit_code, 0);
  EXPECT_NE(off.out.find("basket's x offset"), std::string::npos) << off.out;
}

// Issue 24: --task place carries the box from the start and releases it above the collection
// box's floor; the outcome names the place's events and where the box came to rest.
TEST(CliPlan, ThePlaceTaskPlansAndFlies) {
  const TempDir tmp;
  const std::string out = tmp.file("place.json");
  const CliRun r =
      run("plan --task place --init heuristic --condition -1.5,0.2,0.6,1.5,-0.3,0.7 "
          "--out " +
          out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["passed"].get<bool>());
  EXPECT_TRUE(j["terms"].contains("grasp_position")) << j["terms"].dump();  // the release point
  const CliRun flown = run("simulate --task place " + out + " --seed 1 --out " + out + ".o.json");
  ASSERT_EQ(flown.exit_code, 0) << flown.out;
  std::ifstream in2(out + ".o.json");
  const auto o = nlohmann::json::parse(in2);
  EXPECT_EQ(o["task"], "place");
  EXPECT_TRUE(o["placed"].get<bool>()) << o.dump();
  EXPECT_LT(o["metrics"]["place_offset_m"].get<double>(), 0.05);
  EXPECT_FALSE(o.contains("contact"));
  // A place condition has no task entries.
  const CliRun extra = run(inTemp(
      "plan --task place --init heuristic --condition -1.5,0.2,0.6,1.5,-0.3,0.7,0.1 --out @/x.json",
      tmp));
  EXPECT_EQ(extra.exit_code, 2) << extra.out;
}

// Issue 24: talon mission flies a mission and writes its files; talon eval mission flies it on
// several seeds; bad input and an output over an input are refused.
TEST(CliMission, AMissionIsFlownAndItsBadInputRefused) {
  using talon::dataPath;
  using talon::readFile;
  const TempDir tmp;
  const CliRun r = run("mission cycle-grasp --seed 0 --out " + tmp.file("m"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(tmp.file("m/mission.json"));
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "talon-mission");
  EXPECT_TRUE(j["success"].get<bool>()) << r.out;
  EXPECT_EQ(j["legs"].size(), 12u);
  for (const char* f : {"m/log.csv", "m/mission.png", "m/view.html"})
    EXPECT_GT(std::filesystem::file_size(tmp.file(f)), 1000u) << f;
  const CliRun e = run("eval mission cycle-grasp --runs 2 --jobs 2 --out " + tmp.file("e.json"));
  ASSERT_EQ(e.exit_code, 0) << e.out;
  std::ifstream ein(tmp.file("e.json"));
  const auto ej = nlohmann::json::parse(ein);
  EXPECT_EQ(ej["runs"], 2);
  EXPECT_EQ(ej["missions_completed"]["of"], 2);
  EXPECT_EQ(ej["reports"].size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("e.md")));
  EXPECT_TRUE(std::filesystem::exists(tmp.file("e.png")));
  // Refused, each with an error naming what is wrong, nothing written over an input.
  const std::string mission =
      tmp.write("mine.yaml", readFile(dataPath("config/missions/cycle-grasp.yaml")));
  const struct {
    std::string args, error;
  } bad[] = {
      {"mission nosuch --out " + tmp.file("x"), "nosuch.yaml"},
      {"eval mission cycle-grasp --runs 0", "--runs must be at least 1"},
      {"eval mission " + mission + " --runs 1 --out " + mission,
       "an output never replaces an input"},
      {"eval mission cycle-grasp --runs 1 --out " + dataPath("config/optimizer.yaml"),
       "an output never replaces an input"},
  };
  for (const auto& b : bad) {
    const CliRun x = run(b.args);
    EXPECT_NE(x.exit_code, 0) << b.args;
    EXPECT_NE(x.out.find(b.error), std::string::npos) << b.args << ": " << x.out;
  }
  EXPECT_EQ(readFile(mission), readFile(dataPath("config/missions/cycle-grasp.yaml")));
}

// Issue 25: `talon moving` flies one replanned grasp of a moving box and writes its document,
// log and viewer page (every replanned path among the page's data); `eval moving` fills every
// cell; `bench replan` reports the latency; bad input is refused naming the problem.
TEST(CliMoving, AMovingGraspIsFlownEvaluatedAndItsBadInputRefused) {
  using talon::dataPath;
  using talon::readFile;
  const TempDir tmp;
  const CliRun r = run("moving --condition 0 --speed 0.3 --change --out " + tmp.file("m"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(tmp.file("m/moving.json"));
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "talon-moving");
  EXPECT_EQ(j["method"], "replanned");
  EXPECT_TRUE(j["change"].is_object());
  EXPECT_GT(j["plans"].size(), 20u);
  EXPECT_TRUE(j["plans"][0]["first"].get<bool>());
  const std::string page = readFile(tmp.file("m/view.html"));
  EXPECT_NE(page.find("\"replans\""), std::string::npos);
  EXPECT_GT(std::filesystem::file_size(tmp.file("m/log.csv")), 1000u);
  const CliRun e = run("eval moving --conditions 1 --jobs 2 --out " + tmp.file("e.json"));
  ASSERT_EQ(e.exit_code, 0) << e.out;
  std::ifstream ein(tmp.file("e.json"));
  const auto ej = nlohmann::json::parse(ein);
  EXPECT_EQ(ej["cells"].size(), 20u);  // 5 speeds x change x method
  EXPECT_EQ(ej["runs"].size(), 20u);
  EXPECT_GT(ej["replanning"]["replans"].get<int>(), 0);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("e.md")));
  EXPECT_TRUE(std::filesystem::exists(tmp.file("e.png")));
  const CliRun b = run("bench replan --flights 1 --speed 0.2");
  ASSERT_EQ(b.exit_code, 0) << b.out;
  EXPECT_NE(b.out.find("\"p99\""), std::string::npos) << b.out;
  const struct {
    std::string args, error;
  } bad[] = {
      {"moving --speed -1 --out " + tmp.file("x"), "--speed must be"},
      {"moving --speed nan --out " + tmp.file("x"), "--speed"},
      {"moving --speed 0.9 --out " + tmp.file("x"), "beyond the scene's 0.5 m/s"},
      {"eval moving --conditions 0", "--conditions"},
      {"eval moving --conditions 1 --out " + dataPath("config/scenes/moving.yaml"),
       "an output never replaces an input"},
      {"bench replan --flights 1 --speed 0.9", "beyond the scene's"},
  };
  for (const auto& x : bad) {
    const CliRun o = run(x.args);
    EXPECT_NE(o.exit_code, 0) << x.args;
    EXPECT_NE(o.out.find(x.error), std::string::npos) << x.args << ": " << o.out;
  }
}

// Issue 23: --task gate plans the gate task (its scene, optimizer settings and priors); its
// condition has the gate's roll and pitch after the start and end; the plan is flown through
// the gate its condition poses.
TEST(CliPlan, TheGateTaskPlansAndRefusesWhatItIsNot) {
  const TempDir tmp;
  const std::string out = tmp.file("gate.json");
  const CliRun r =
      run("plan --task gate --init heuristic --condition -2,0.3,0.1,2,-0.2,0.2,0.3,0.1 "
          "--out " +
          out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["condition"].size(), 8u);
  EXPECT_TRUE(j["passed"].get<bool>());
  EXPECT_TRUE(j["terms"].contains("gate_clearance")) << j["terms"].dump();
  EXPECT_LE(j["iterations"].get<int>(), 300);  // config/gate/optimizer.yaml's limit
  // The file carries the condition's gate (four bars, drawn by --plot); no object.
  ASSERT_EQ(j["task_boxes"].size(), 4u);
  EXPECT_FALSE(j["scene"].contains("object"));
  // A file option beside --task overrides it: the grasp's optimizer (60 iterations).
  const CliRun grasp_opt = run(
      "plan --task gate --optimizer " + std::string(TALON_SOURCE_DIR) +
      "/config/optimizer.yaml --init heuristic --condition -2,0.3,0.1,2,-0.2,0.2,0.5,0.2 --out " +
      out + ".2");
  ASSERT_NE(grasp_opt.exit_code, 2) << grasp_opt.out;
  std::ifstream in2(out + ".2");
  EXPECT_LE(nlohmann::json::parse(in2)["iterations"].get<int>(), 60);
  const std::pair<const char*, const char*> bad[] = {
      {"plan --task gate --condition -2,0,0,2,0,0 --out @/x.json", "8 entries"},
      {"plan --task gate --condition -2,0,0,2,0,0,1.2,0 --out @/x.json", "roll"},
      {"plan --task gate --start -2,0,1.5 --end 2,0,1.5 --out @/x.json", "8 entries"},
      {"plan --task gate --prior " TALON_SOURCE_DIR
       "/models/prior-online.safetensors --condition -2,0,0,2,0,0,0,0 --out @/x.json",
       "a condition of this task has 8"},
      {"plan --task juggle --condition -2,0,0,2,0,0 --out @/x.json", "--task"}};
  for (const auto& [args, why] : bad) {
    const CliRun b = run(inTemp(args, tmp));
    EXPECT_NE(b.exit_code, 0) << args;
    EXPECT_NE(b.out.find(why), std::string::npos) << args << ": " << b.out;
  }
  // The plan flies through the gate posed by its condition; the outcome names the gate's events.
  const CliRun flown = run("simulate --task gate " + out + " --seed 1 --out " + out + ".o.json");
  ASSERT_EQ(flown.exit_code, 0) << flown.out;
  std::ifstream in3(out + ".o.json");
  const auto o = nlohmann::json::parse(in3);
  EXPECT_EQ(o["task"], "gate");
  EXPECT_TRUE(o["crossed"].get<bool>()) << o.dump();
  EXPECT_TRUE(o["clear"].get<bool>()) << o.dump();
  EXPECT_TRUE(o["complete"].get<bool>()) << o.dump();
  EXPECT_FALSE(o.contains("contact"));
}

}  // namespace

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST(CliSimulate, OutcomesAreByteIdenticalAcrossRunsAndJobCounts) {
  const TempDir tmp;
  const std::string dir = tmp.path();
  const char* conditions[] = {"-1.5,0.2,0.5,1.5,-0.3,0.4", "-1.2,-0.4,0.3,1.8,0.2,0.6",
                              "-1.9,0.5,0.7,1.1,-0.5,0.3"};
  std::ofstream list1(dir + "/list1.txt"), list2(dir + "/list2.txt");
  for (int k = 0; k < 3; ++k) {
    const std::string traj = dir + "/traj" + std::to_string(k) + ".json";
    ASSERT_EQ(run(std::string("plan --condition ") + conditions[k] + " --out " + traj).exit_code,
              0);
    for (int seed = 0; seed < 2; ++seed) {
      const std::string tag = std::to_string(k) + "_" + std::to_string(seed);
      list1 << traj << " " << seed << " " << dir << "/a" << tag << ".json\n";
      list2 << traj << " " << seed << " " << dir << "/b" << tag << ".json\n";
    }
  }
  list1.close();
  list2.close();
  const CliRun one = run("simulate --batch " + dir + "/list1.txt --jobs 1");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const CliRun two = run("simulate --batch " + dir + "/list2.txt --jobs 2");
  ASSERT_EQ(two.exit_code, 0) << two.out;
  for (int k = 0; k < 3; ++k)
    for (int seed = 0; seed < 2; ++seed) {
      const std::string tag = std::to_string(k) + "_" + std::to_string(seed);
      const std::string a = slurp(dir + "/a" + tag + ".json"),
                        b = slurp(dir + "/b" + tag + ".json");
      EXPECT_FALSE(a.empty());
      EXPECT_EQ(a, b) << tag;
    }
  // A single rollout equals its batch twin.
  ASSERT_EQ(run("simulate " + dir + "/traj0.json --seed 1 --out " + dir + "/single.json").exit_code,
            0);
  EXPECT_EQ(slurp(dir + "/single.json"), slurp(dir + "/a0_1.json"));
  // The default grasp succeeds.
  const auto outcome = nlohmann::json::parse(slurp(dir + "/a0_0.json"));
  EXPECT_TRUE(outcome["complete"].get<bool>()) << outcome.dump();
}

TEST(CliSimulate, BadInputIsAClearError) {
  const char* bad[] = {"simulate /nonexistent.json --out @/o.json", "simulate --out @/o.json",
                       "simulate --batch /nonexistent.txt",
                       "sim export-mjcf --out /nonexistent-dir/x.xml"};
  const TempDir tmp;
  for (const char* args : bad) {
    const CliRun r = run(inTemp(args, tmp));
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_EQ(countLines(r.out), 1) << args << ": " << r.out;
  }
  const std::string not_traj = tmp.write("not_traj.json", "{\"z\": [1, 2]}");
  const CliRun r = run("simulate " + not_traj + " --out " + tmp.file("o.json"));
  EXPECT_NE(r.out.find("not a Talon trajectory file"), std::string::npos) << r.out;
}

TEST(CliSimulate, ExportsACompilableModel) {
  const TempDir tmp;
  const std::string path = tmp.file("model.xml");
  ASSERT_EQ(run("sim export-mjcf --out " + path).exit_code, 0);
  const std::string xml = slurp(path);
  for (const char* needle :
       {"<connect", "name=\"elbow0a1\"", "finger_l", "name=\"object\"", "rotor3", "table0"})
    EXPECT_NE(xml.find(needle), std::string::npos) << needle;
}

}  // namespace

namespace {

TEST(CliEvolve, MpiRunEqualsTheSingleProcessRun) {
  const TempDir tmp;
  const std::string dir = tmp.path();
  ASSERT_EQ(std::system(("mkdir -p " + dir + "/one " + dir + "/two").c_str()), 0);
  const std::string prior = std::string(TALON_SOURCE_DIR) + "/models/prior-offline.safetensors";
  const std::string common = " evolve --from " + prior + " --evolution " +
                             std::string(TALON_SOURCE_DIR) +
                             "/config/evolution-small.yaml --jobs 1 --out ";
  const CliRun one = run(common + dir + "/one/prior.safetensors");
  ASSERT_EQ(one.exit_code, 0) << one.out;
  const std::string mpirun =
      "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np 2 ";
  const std::string command =
      mpirun + talon::test::talonBinary() + common + dir + "/two/prior.safetensors 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const auto a = talon::learn::TrajectoryPrior::load(dir + "/one/prior.safetensors");
  const auto b = talon::learn::TrajectoryPrior::load(dir + "/two/prior.safetensors");
  EXPECT_EQ(b.metadata().at("processes"), "2");
  ASSERT_EQ(a.mlp().layers().size(), b.mlp().layers().size());
  for (std::size_t i = 0; i < a.mlp().layers().size(); ++i) {
    EXPECT_EQ(a.mlp().layers()[i].weight, b.mlp().layers()[i].weight) << "layer " << i;  // bitwise
    EXPECT_EQ(a.mlp().layers()[i].bias, b.mlp().layers()[i].bias) << "layer " << i;
  }
}

}  // namespace

namespace {

TEST(CliPlan, FromTheShippedPriorNeedsFewIterations) {
  const TempDir tmp;
  const std::string out = tmp.file("plan_prior.json");
  const std::string prior = std::string(TALON_SOURCE_DIR) + "/models/prior-online.safetensors";
  const CliRun r = run("plan --condition -1.3,0.1,0.4,1.6,-0.2,0.5 --init prior --prior " + prior +
                       " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["passed"].get<bool>());
  EXPECT_LT(j["iterations"].get<int>(), 40);  // the heuristic needs ~105
  // A corrupt model file is refused with a one-line message.
  const std::string bad = tmp.write("bad_prior.safetensors", "garbage");
  const CliRun b = run("plan --condition -1.3,0.1,0.4,1.6,-0.2,0.5 --init prior --prior " + bad +
                       " --out " + out);
  EXPECT_NE(b.exit_code, 0);
  EXPECT_EQ(countLines(b.out), 1) << b.out;
  EXPECT_NE(b.out.find("not a valid safetensors model"), std::string::npos) << b.out;
}

}  // namespace

TEST(CliConfig, ShowListsEveryFieldWithUnitAndRange) {
  const CliRun r = run("config show optimizer");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("time_weight"), std::string::npos);
  EXPECT_NE(r.out.find("1/s"), std::string::npos);
  EXPECT_NE(r.out.find("lbfgs.memory"), std::string::npos);
  EXPECT_NE(r.out.find("[3, 64]"), std::string::npos);
  EXPECT_NE(r.out.find("calibration.tau_J"), std::string::npos);
  for (const char* which : {"robot", "heuristic", "sim", "evolution"})
    EXPECT_EQ(run(std::string("config show ") + which).exit_code, 0) << which;
  const CliRun bad = run("config show nothing");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("unknown settings 'nothing'"), std::string::npos);
}

// simulate flies the file's z: a file whose z was edited after planning is refused.
TEST(CliSimulate, RefusesAFileWhoseZWasEdited) {
  const TempDir tmp;
  const std::string dir = tmp.path();
  const CliRun plan = run("plan --condition -1.5,0.1,0.5,1.5,-0.2,0.4 --out " + dir + "/t.json");
  ASSERT_EQ(plan.exit_code, 0) << plan.out;
  std::ifstream in(dir + "/t.json");
  nlohmann::json j = nlohmann::json::parse(in);
  j["z"][1] = j["z"][1].get<double>() + 0.1;
  std::ofstream(dir + "/edited.json") << j.dump();
  const CliRun sim = run("simulate " + dir + "/edited.json --out " + dir + "/o.json");
  EXPECT_EQ(sim.exit_code, 2);
  EXPECT_NE(sim.out.find("disagrees with the trajectory of \"z\""), std::string::npos) << sim.out;
  EXPECT_EQ(run("simulate " + dir + "/t.json --out " + dir + "/o.json").exit_code, 0);
}

namespace talon::test {
namespace {

// Progress is drawn for a terminal or on request, never into captured output by default.
TEST(Cli, ProgressOnlyForATerminalOrOnRequest) {
  const std::string args = "bench plan --conditions 20 --seed 3";
  const CliRun plain = runTalon(args, 120);
  ASSERT_EQ(plain.exit_code, 0) << plain.out;
  EXPECT_EQ(plain.out.find("ETA"), std::string::npos) << plain.out;
  const CliRun asked = runTalon(args, 120, "TALON_PROGRESS=1");
  ASSERT_EQ(asked.exit_code, 0) << asked.out;
  EXPECT_NE(asked.out.find("bench plan: 20/20, ETA 0 s"), std::string::npos) << asked.out;
  const CliRun quiet = runTalon("--quiet " + args, 120, "TALON_PROGRESS=1");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.out;
  EXPECT_EQ(quiet.out.find("ETA"), std::string::npos) << quiet.out;
}

}  // namespace
}  // namespace talon::test
