// End-to-end checks of issue 12's commands: the EAC grasping cost planned and flown, the Q4 and
// Q5 evaluations on a few scenes, and `talon reproduce` skipping finished experiments.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cli_run.h"
#include "temp_dir.h"

namespace {

using talon::test::CliRun;
using talon::test::runTalon;
using talon::test::TempDir;

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
    ++n;
  return n;
}

TEST(ReproduceCli, EacGraspCostPlansTheDefaultConditionAndIsFlown) {
  TempDir tmp;
  const CliRun plan = runTalon(
      "plan --grasp-cost eac --init prior --condition "
      "-1.5,0.2,0.5,1.5,-0.3,0.4 --out " +
          tmp.file("eac.json"),
      120);
  EXPECT_TRUE(plan.exit_code == 0 || plan.exit_code == 1) << plan.out;  // 1: not usable
  EXPECT_NE(plan.out.find("grasp cost eac: lambda_EAC E_EAC"), std::string::npos) << plan.out;
  const std::string file = tmp.read("eac.json");
  EXPECT_NE(file.find("\"grasp_cost\": \"learned\""), std::string::npos);
  EXPECT_NE(file.find("\"grasp_learned\""), std::string::npos);
  const CliRun fly =
      runTalon("simulate " + tmp.file("eac.json") + " --out " + tmp.file("o.json"), 120);
  EXPECT_TRUE(fly.exit_code == 0 || fly.exit_code == 1) << fly.out;  // 1: not complete
  EXPECT_NE(fly.out.find("contact "), std::string::npos) << fly.out;
  // A FIFO as a settings file is refused at once (reading it would block).
  ASSERT_EQ(::mkfifo(tmp.file("fifo.yaml").c_str(), 0600), 0);
  const CliRun fifo =
      runTalon("plan --grasp-cost eac --critic-config " + tmp.file("fifo.yaml") +
                   " --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out " + tmp.file("f.json"),
               20);
  EXPECT_EQ(fifo.exit_code, 2) << fifo.out;
  EXPECT_NE(fifo.out.find("not a regular file"), std::string::npos) << fifo.out;
  const CliRun bad = runTalon("plan --grasp-cost xyz --condition -1.5,0.2,0.5,1.5,-0.3,0.4 --out " +
                              tmp.file("x.json"));
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
}

TEST(ReproduceCli, GraspCostAndConsistencyEvaluationsOnAFewScenes) {
  TempDir tmp;
  const CliRun q5 =
      runTalon("--quiet eval grasp-cost --conditions 3 --jobs 2 --out " + tmp.file("q5.json"), 300);
  ASSERT_EQ(q5.exit_code, 0) << q5.out;
  EXPECT_NE(q5.out.find("| EAC cost |"), std::string::npos) << q5.out;
  EXPECT_TRUE(std::filesystem::exists(tmp.file("q5.png")));
  const CliRun q4 = runTalon(
      "--quiet eval consistency --sensitivity-conditions 1 --nearby 3 "
      "--development 30 --evaluation 2 --jobs 2 --out " +
          tmp.file("q4.json"),
      300);
  ASSERT_EQ(q4.exit_code, 0) << q4.out;
  EXPECT_EQ(count(q4.out, "| online |"), 1) << q4.out;
  EXPECT_TRUE(std::filesystem::exists(tmp.file("q4.png")));
  const CliRun no_gate =
      runTalon("evolve --from x --out " + tmp.file("e.safetensors") + " --recovery-only");
  EXPECT_EQ(no_gate.exit_code, 2) << no_gate.out;
  // Refused before any work: outputs that would collide with their .md / .png siblings or with
  // an input, empty outputs, bad waypoint counts, thread counts out of range.
  const std::string model = std::string(TALON_SOURCE_DIR) + "/models/prior-online.safetensors";
  for (const std::string& bad : std::vector<std::string>{
           "eval grasp-cost --conditions 1 --out " + tmp.file("q5.png"),
           "eval grasp-cost --conditions 1 --out ''", "eval consistency --out " + tmp.file("q4.md"),
           "eval feedback --conditions 1 --out " + tmp.file("x"),
           "eval grasp-cost --conditions 1 --jobs 100000 --out " + tmp.file("a.json"),
           "evolve --from " + model + " --out " + model, "experiment waypoints --out ''",
           "experiment waypoints --counts 3,,5 --out " + tmp.file("w"),
           "experiment waypoints --counts 3.5 --out " + tmp.file("w"),
           "experiment waypoints --counts 3,3 --out " + tmp.file("w")}) {
    const CliRun r = runTalon("--quiet " + bad, 60);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(tmp.file("w")));
}

TEST(ReproduceCli, SkipsFinishedExperimentsAndRerunsChangedOnes) {
  TempDir tmp;
  const std::string args = "reproduce --only waypoints --out " + tmp.file("r") + " --update-doc " +
                           tmp.file("doc/RESULTS.md");
  std::filesystem::create_directories(tmp.file("doc"));
  tmp.write("doc/RESULTS.md", "# Results\n\nhand-written text\n");
  const CliRun first = runTalon(args, 300);
  ASSERT_EQ(first.exit_code, 0) << first.out;
  EXPECT_NE(first.out.find("[1/1] waypoints: talon experiment waypoints"), std::string::npos);
  const std::string results = tmp.read("r/RESULTS.md");
  EXPECT_NE(results.find("Waypoint count"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("doc/figures/reproduce-small/waypoints.png")));
  const auto stamp = std::filesystem::last_write_time(tmp.file("r/waypoints/waypoints.json"));
  const CliRun second = runTalon(args, 300);
  ASSERT_EQ(second.exit_code, 0) << second.out;
  EXPECT_NE(second.out.find("done before"), std::string::npos) << second.out;
  EXPECT_EQ(std::filesystem::last_write_time(tmp.file("r/waypoints/waypoints.json")), stamp);
  const std::string doc = tmp.read("doc/RESULTS.md");
  EXPECT_EQ(count(doc, "<!-- talon reproduce: begin"), 1) << doc;  // replaced, not appended
  EXPECT_NE(doc.find("hand-written text"), std::string::npos);
  // A damaged record is not trusted: the experiment runs again.
  tmp.write("r/waypoints/done.json", "{\"command\": ");
  const CliRun third = runTalon(args, 300);
  ASSERT_EQ(third.exit_code, 0) << third.out;
  EXPECT_NE(third.out.find("unreadable done.json, rerun"), std::string::npos) << third.out;
  // A missing output is not trusted either.
  std::filesystem::remove(tmp.file("r/waypoints/waypoints.png"));
  const CliRun fourth = runTalon(args, 300);
  ASSERT_EQ(fourth.exit_code, 0) << fourth.out;
  EXPECT_NE(fourth.out.find("waypoints/waypoints.png is missing, rerun"), std::string::npos)
      << fourth.out;
  // Another build of the program is not trusted (a changed simulator changes results that no
  // model or settings file records): the same binary with one byte appended reruns.
  const std::string rebuilt = tmp.file("talon-rebuilt");
  std::filesystem::copy_file(talon::test::talonBinary(), rebuilt);
  std::ofstream(rebuilt, std::ios::app | std::ios::binary) << '\0';
  std::filesystem::permissions(rebuilt, std::filesystem::perms::owner_all);
  setenv("TALON_TEST_BINARY", rebuilt.c_str(), 1);
  const CliRun other = runTalon(args, 300, std::string("TALON_DATA_DIR=") + TALON_SOURCE_DIR);
  unsetenv("TALON_TEST_BINARY");
  ASSERT_EQ(other.exit_code, 0) << other.out;
  EXPECT_NE(other.out.find("finished with another program, inputs or options, rerun"),
            std::string::npos)
      << other.out;
  for (const std::string& bad :
       std::vector<std::string>{"reproduce --only , --out " + tmp.file("r"),
                                "reproduce --only '' --out " + tmp.file("r"),
                                "reproduce --out '' --list", "reproduce --jobs -5 --list",
                                "reproduce --only waypoints --out " + tmp.file("r") +
                                    " --update-doc " + tmp.file("r/waypoints/waypoints.json")}) {
    const CliRun r = runTalon(bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out;
  }
  const CliRun unknown = runTalon("reproduce --only q9 --out " + tmp.file("r"));
  EXPECT_EQ(unknown.exit_code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("no experiment 'q9'"), std::string::npos) << unknown.out;
  const CliRun scale = runTalon("reproduce --scale huge --list");
  EXPECT_EQ(scale.exit_code, 2) << scale.out;
}

TEST(ReproduceCli, ListsTheCrossTaskStudiesAndComposesTheirTable) {
  // Both tasks beside the grasp's experiments, each by its own eval command.
  const CliRun list = runTalon("reproduce --list --out r");
  ASSERT_EQ(list.exit_code, 0) << list.out;
  for (const char* line :
       {"gate: talon eval init --task gate --fly --conditions 2000 --seed 900 --out r/gate/",
        "throw: talon eval init --task throw --fly --conditions 2000 --seed 900 --out r/throw/",
        "throw-select: talon eval select --task throw --conditions 2000 --seed 900 --out "
        "r/throw-select/"})
    EXPECT_NE(list.out.find(line), std::string::npos) << line << "\n" << list.out;
  // The table from three small records; a record of the wrong study is refused by name.
  TempDir tmp;
  const std::string g = tmp.file("g.json"), t = tmp.file("t.json"), s = tmp.file("s.json");
  for (const std::string& study : {"eval init --task gate --fly --conditions 3 --out " + g,
                                   "eval init --task throw --fly --conditions 3 --out " + t,
                                   "eval select --task throw --conditions 3 --out " + s})
    ASSERT_EQ(runTalon("--quiet " + study + " --jobs 2", 300).exit_code, 0) << study;
  const CliRun table = runTalon("experiment cross-task --gate " + g + " --throw " + t +
                                " --select " + s + " --out " + tmp.file("x.json"));
  ASSERT_EQ(table.exit_code, 0) << table.out;
  EXPECT_NE(table.out.find("| eac | - | - | - | - | - |"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("gate: online below heuristic in iterations"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("x.png")));
  const CliRun swapped = runTalon("experiment cross-task --gate " + t + " --throw " + g +
                                  " --select " + s + " --out " + tmp.file("y.json"));
  EXPECT_EQ(swapped.exit_code, 2) << swapped.out;
  EXPECT_NE(swapped.out.find("is of the task 'throw'"), std::string::npos) << swapped.out;
}

}  // namespace
