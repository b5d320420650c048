// The `talon` program under hostile input (issue 10): every case gets one clear line and a
// documented exit code (0 ok, 1 planned but not usable, 2 bad input, 3 internal error), never a
// crash, a hang (each run has a time limit), a silently accepted corrupt file, or a write to
// the wrong place. docs/RELIABILITY.md lists these probes.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/un.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>

#include "cli_run.h"
#include "talon/learn/dataset.h"
#include "talon/learn/prior.h"
#include "talon/learn/safetensors.h"

namespace {

using talon::VecX;
using talon::test::CliRun;
using talon::test::countLines;
using talon::test::inTemp;
using talon::test::TempDir;

const std::string kSource = TALON_SOURCE_DIR;
const std::string kCondition = "-1.5,0.2,0.5,1.5,-0.3,0.4";
const std::string kOffline = kSource + "/models/prior-offline.safetensors";

CliRun run(const std::string& args, int timeout_s = 120) {
  return talon::test::runTalon(args, timeout_s);
}

// An input error: exit 2, one line, naming @p needle.
void expectInputError(const CliRun& r, const std::string& needle, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << what << ": " << r.out;
  EXPECT_EQ(countLines(r.out), 1) << what << ": " << r.out;
  EXPECT_NE(r.out.find(needle), std::string::npos)
      << what << ": expected '" << needle << "' in " << r.out;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void writeJson(const std::string& path, const nlohmann::json& j) {
  std::ofstream(path) << j.dump();
}

// A trajectory file planned once for the whole suite.
class Planned : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const CliRun r = run("plan --condition " + kCondition + " --out " + dir_->file("t.json"));
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string planned() { return dir_->file("t.json"); }
  static nlohmann::json plannedJson() { return readJson(planned()); }
  static inline TempDir* dir_ = nullptr;
};

// ------------------------------------------------------------------ models

// The shipped Offline prior, re-saved (so with a valid checksum) after @p edit.
std::string editedModel(const TempDir& tmp, const std::string& name,
                        const std::function<void(talon::learn::SafeTensors*)>& edit) {
  talon::learn::SafeTensors st = talon::learn::SafeTensors::load(kOffline);
  edit(&st);
  const std::string path = tmp.file(name);
  st.save(path);
  return path;
}

std::string planWithPrior(const std::string& model, const std::string& out) {
  return "plan --condition " + kCondition + " --init prior --prior " + model + " --out " + out;
}

TEST(HostileModel, NegativeOrTextWaypointEntriesAreRefusedNotACrash) {
  const TempDir tmp;
  for (const char* value : {"-5", "abc", "1e3", "99999"}) {
    const std::string model = editedModel(
        tmp, std::string("m") + value + ".safetensors",
        [&](talon::learn::SafeTensors* st) { st->metadata["waypoint_entries"] = value; });
    const CliRun r = run(planWithPrior(model, tmp.file("o.json")));
    expectInputError(r, "waypoint_entries", value);
    EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
  }
}

TEST(HostileModel, AFlippedByteIsDetected) {
  const TempDir tmp;
  std::ifstream in(kOffline, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  bytes[bytes.size() - 1000] ^= 0x10;  // inside the weights
  const std::string model = tmp.write("flipped.safetensors", bytes);
  expectInputError(run(planWithPrior(model, tmp.file("o.json"))), "checksum mismatch",
                   "flipped byte");
  bytes = bytes.substr(0, bytes.size() / 3);
  expectInputError(run(planWithPrior(tmp.write("cut.safetensors", bytes), tmp.file("o.json"))),
                   "not a valid safetensors model", "truncated");
}

TEST(HostileModel, NonFiniteWeightsOrNormalizationAreRefused) {
  const TempDir tmp;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::string weights = editedModel(
      tmp, "w.safetensors", [&](auto* st) { st->tensors.at("layers.1.weight").values[3] = nan; });
  expectInputError(run(planWithPrior(weights, tmp.file("o.json"))), "is not finite", "NaN weight");
  const std::string norm = editedModel(
      tmp, "n.safetensors", [&](auto* st) { st->tensors.at("norm.u_mean").values[0] = inf; });
  expectInputError(run(planWithPrior(norm, tmp.file("o.json"))), "is not finite", "inf mean");
}

TEST(HostileModel, WrongShapesAreRefused) {
  const TempDir tmp;
  // 5 inputs: drop one column of the first layer and one normalization entry.
  const std::string five = editedModel(tmp, "five.safetensors", [](auto* st) {
    auto& w = st->tensors.at("layers.0.weight");
    const long rows = w.shape[0];
    std::vector<double> v;
    for (long r = 0; r < rows; ++r)
      for (long c = 0; c < 5; ++c)
        v.push_back(w.values[r * 6 + c]);
    w.shape = {rows, 5};
    w.values = v;
    for (const char* n : {"norm.c_mean", "norm.c_std"}) {
      st->tensors.at(n).shape = {5};
      st->tensors.at(n).values.resize(5);
    }
    std::string a = st->metadata.at("architecture");
    st->metadata["architecture"] = "5" + a.substr(a.find('-'));
  });
  expectInputError(run(planWithPrior(five, tmp.file("o.json"))), "does not map a condition",
                   "5 inputs");
  // 100 outputs: a last layer with 100 rows.
  const std::string hundred = editedModel(tmp, "hundred.safetensors", [](auto* st) {
    int last = 0;
    while (st->tensors.count("layers." + std::to_string(last + 1) + ".weight"))
      ++last;
    auto& w = st->tensors.at("layers." + std::to_string(last) + ".weight");
    w.values.resize(100 * w.shape[1], 0.1);
    w.shape[0] = 100;
    auto& b = st->tensors.at("layers." + std::to_string(last) + ".bias");
    b.values.resize(100, 0.0);
    b.shape = {100};
    for (const char* n : {"norm.u_mean", "norm.u_std"}) {
      st->tensors.at(n).values.resize(100, 1.0);
      st->tensors.at(n).shape = {100};
    }
    std::string a = st->metadata.at("architecture");
    st->metadata["architecture"] = a.substr(0, a.rfind('-')) + "-100";
  });
  expectInputError(run(planWithPrior(hundred, tmp.file("o.json"))),
                   "its 100 outputs are not a trajectory z", "100 outputs");
}

// Issue 22 item 1: a sealed critic whose bias is empty used to crash `plan --deploy` (exit 139);
// item 10: thresholds and standardizations outside their documented ranges used to load.
TEST(HostileModel, ForgedCriticsAreRefusedNotACrash) {
  const TempDir tmp;
  const std::string critic = kSource + "/models/critic.safetensors";
  auto forged = [&](const std::string& name,
                    const std::function<void(talon::learn::SafeTensors*)>& edit) {
    talon::learn::SafeTensors st = talon::learn::SafeTensors::load(critic);
    edit(&st);
    st.save(tmp.file(name));
    return "plan --condition " + kCondition + " --deploy --critic " + tmp.file(name) + " --out " +
           tmp.file("o.json");
  };
  expectInputError(
      run(forged("empty.safetensors",
                 [](auto* st) {
                   st->tensors.at("members.0.layers.0.bias") = talon::learn::Tensor{{0}, {}};
                 })),
      "has shape [0]", "empty bias");
  expectInputError(run(forged("std.safetensors",
                              [](auto* st) { st->tensors.at("features.std").values[0] = 1e-300; })),
                   "features.std", "tiny feature spread");
  expectInputError(
      run(forged("tau.safetensors", [](auto* st) { st->metadata["tau_eac"] = "1e308"; })),
      "tau_eac", "huge tau_eac");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
}

// ------------------------------------------------------------------ datasets and training

talon::learn::TrajectoryDataset smallDataset(int rows) {
  talon::learn::TrajectoryDataset d = talon::learn::TrajectoryDataset::empty(36);
  for (int r = 0; r < rows; ++r) {
    VecX z = VecX::Constant(36, 0.1 * r);
    z.tail(6).setConstant(0.5);
    d.append(VecX::Constant(6, 0.01 * r), z, z, 10.0, 20);
  }
  return d;
}

TEST(HostileDataset, NanRowsEpochsZeroAndCorruptionAreRefused) {
  const TempDir tmp;
  talon::learn::TrajectoryDataset d = smallDataset(20);
  d.u_star(4, 7) = std::numeric_limits<double>::quiet_NaN();
  d.save(tmp.file("nan.h5"));
  const std::string train = "train prior --out " + tmp.file("m.safetensors") + " --data ";
  expectInputError(run(train + tmp.file("nan.h5")), "non-finite", "NaN row");
  smallDataset(20).save(tmp.file("good.h5"));
  expectInputError(run(train + tmp.file("good.h5") + " --epochs 0"), "max_epochs", "--epochs 0");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("m.safetensors")));
  // A flipped byte in the data, and a truncated file.
  std::ifstream in(tmp.file("good.h5"), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = bytes.rfind(std::string("\x9a\x99\x99\x99\x99\x99\xb9\x3f", 8));  // 0.1
  ASSERT_NE(at, std::string::npos);
  bytes[at + 3] ^= 0x01;
  tmp.write("flipped.h5", bytes);
  const CliRun flipped = run(train + tmp.file("flipped.h5"));
  EXPECT_EQ(flipped.exit_code, 2) << flipped.out;
  EXPECT_NE(flipped.out.find("mismatch"), std::string::npos) << flipped.out;
  tmp.write("cut.h5", bytes.substr(0, bytes.size() / 2));
  EXPECT_EQ(run(train + tmp.file("cut.h5")).exit_code, 2);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("m.safetensors")));
}

// Issue 22 items 3 and 6: on a full disk an HDF5 dataset write used to crash at exit (139) or,
// partly full, seal a corrupt file with exit 0. Now every output fails cleanly: exit 2, one
// line, nothing left in the folder.
TEST(HostileDisk, AFullDiskFailsTheWriteCleanlyAndLeavesNothing) {
  const TempDir tmp;
  for (const long free_bytes : {0L, 3000L, 7000L}) {
    const CliRun r = talon::test::runTalonOnAFullDisk(
        "--quiet dataset offline --conditions 4 --seed 3 --out " + tmp.file("d.h5"), free_bytes);
    EXPECT_EQ(r.exit_code, 2) << free_bytes << ": " << r.out;
    EXPECT_NE(r.out.find("write failed"), std::string::npos) << free_bytes << ": " << r.out;
    EXPECT_TRUE(std::filesystem::is_empty(tmp.path())) << free_bytes;
  }
  // With room, the same command writes a dataset that loads.
  const CliRun ok = talon::test::runTalonOnAFullDisk(
      "--quiet dataset offline --conditions 4 --seed 3 --out " + tmp.file("d.h5"), 10000000L);
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_EQ(talon::learn::TrajectoryDataset::load(tmp.file("d.h5")).size(), 4);
}

// Issue 22 item 7: one finite but absurd row, or a z width other than the layout's, used to
// train and write a model no loader accepts (exit 0). Now refused before training; nothing is
// written.
TEST(HostileDataset, RowsNoPlannerCouldUseAreRefusedBeforeTraining) {
  const TempDir tmp;
  talon::learn::TrajectoryDataset huge = smallDataset(20);
  huge.u_star(7, 2) = 1e300;
  huge.save(tmp.file("huge.h5"));
  const std::string train =
      "train prior --epochs 2 --out " + tmp.file("m.safetensors") + " --data ";
  expectInputError(run(train + tmp.file("huge.h5")), "row 7", "a 1e300 row");
  for (const int width : {1, 20, 37}) {
    talon::learn::TrajectoryDataset d = talon::learn::TrajectoryDataset::empty(width);
    for (int r = 0; r < 20; ++r) {
      const VecX z = VecX::Constant(width, 0.5 + 0.01 * r);
      d.append(VecX::Constant(6, 0.01 * r), z, z, 10.0, 20);
    }
    const std::string path = tmp.file("w" + std::to_string(width) + ".h5");
    d.save(path);
    expectInputError(run(train + path), "the planner's layout 36",
                     "width " + std::to_string(width));
  }
  talon::learn::TrajectoryDataset zero = smallDataset(20);
  zero.u_star(3, 33) = 0.0;
  zero.save(tmp.file("zero.h5"));
  expectInputError(run(train + tmp.file("zero.h5")), "duration is not positive", "a 0 s piece");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("m.safetensors")));
  // A good dataset trains, and the written model is the one that loads.
  smallDataset(20).save(tmp.file("good.h5"));
  const CliRun ok = run(train + tmp.file("good.h5"));
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  EXPECT_NO_THROW(talon::learn::TrajectoryPrior::load(tmp.file("m.safetensors")));
}

// Issue 22 item 9: with room for the outcome but not the log, simulate wrote the outcome and
// then failed, leaving half its outputs. All of them or none.
TEST_F(Planned, ASimulationThatCannotWriteEveryOutputWritesNone) {
  const TempDir tmp;
  const std::string args = "--quiet simulate " + planned() + " --out " + tmp.file("o.json") +
                           " --log " + tmp.file("l.csv") + " --plot " + tmp.file("p.png");
  const CliRun r = talon::test::runTalonOnAFullDisk(args, 30000);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("l.csv: write failed"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::is_empty(tmp.path()));
  const CliRun ok = run(args);
  ASSERT_EQ(ok.exit_code, 0) << ok.out;
  for (const char* f : {"o.json", "l.csv", "p.png"})
    EXPECT_GT(std::filesystem::file_size(tmp.file(f)), 0U) << f;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(tmp.path()),
                          std::filesystem::directory_iterator()),
            3);  // no temporaries left
}

// ------------------------------------------------------------------ configuration files

TEST(HostileConfig, EmptyDuplicateAndImplausibleFilesAreRefused) {
  const TempDir tmp;
  const std::string plan = "plan --condition " + kCondition + " --out " + tmp.file("o.json");
  expectInputError(run(plan + " --scene " + tmp.write("empty.yaml", "")), "file is empty",
                   "empty scene");
  expectInputError(run(plan + " --scene " + tmp.path()), "is a directory", "directory as scene");
  expectInputError(
      run(plan + " --robot " + tmp.write("dup.yaml", "platform:\n  mass_kg: 1.8\n  mass_kg: 3\n")),
      "duplicate key 'mass_kg'", "duplicate key");
  expectInputError(run(plan + " --robot " + tmp.write("weak.yaml", "rotors:\n  thrust_max_n: 1\n")),
                   "cannot lift", "weak rotors");
  expectInputError(
      run(plan + " --robot " + tmp.write("heavy.yaml", "platform:\n  mass_kg: 1e308\n")),
      "platform.mass_kg", "1e308 kg");
  expectInputError(run(plan + " --robot " + tmp.write("hex.yaml", "platform:\n  mass_kg: 0x10\n")),
                   "decimal number", "hex in YAML");
  // The second probe: a second YAML document was ignored; a tau_J that passes every plan.
  expectInputError(
      run(plan + " --robot " +
          tmp.write("two.yaml", "platform:\n  mass_kg: 1.8\n---\nplatform:\n  mass_kg: 3\n")),
      "line 4: a second YAML document", "second document");
  // An optimizer file without its calibration has no pass test.
  std::ifstream in(kSource + "/config/optimizer.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text = text.substr(0, text.find("calibration:"));
  expectInputError(run(plan + " --optimizer " + tmp.write("uncal.yaml", text)), "tau_J",
                   "no calibration");
  std::ifstream full_in(kSource + "/config/optimizer.yaml");
  std::string full((std::istreambuf_iterator<char>(full_in)), std::istreambuf_iterator<char>());
  const std::size_t tau = full.find("tau_J:");
  ASSERT_NE(tau, std::string::npos);
  full = full.substr(0, tau) + "tau_J: 1e308" + full.substr(full.find('\n', tau));
  expectInputError(run(plan + " --optimizer " + tmp.write("lax.yaml", full)), "must be <= 1e+06",
                   "tau_J 1e308");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
  // Stop 31 (probe 381): gains of 1e9 made every rollout diverge, with exit 0.
  expectInputError(run("config show sim --file " +
                       tmp.write("stiff.yaml", "gains:\n  position: [1e9, 1e9, 1e9]\n")),
                   "gains.position: must be [0, 1000]", "gains 1e9");
}

// Issue 22, item 13: a file that is not a settings file (here shaped like /etc/shadow) is refused
// naming the file and the line, never quoting what it holds.
TEST(HostileConfig, AFileThatIsNoSettingsFileIsNotQuoted) {
  const TempDir tmp;
  const std::string secret = "$y$j9T$SECRETHASH";
  const std::string shadow =
      tmp.write("shadow", "root:" + secret + ":20228:0:99999:7:::\ndaemon:*:19000:0:99999:7:::\n");
  for (const std::string& args :
       {"config show robot --file " + shadow,
        "plan --condition " + kCondition + " --robot " + shadow + " --out " + tmp.file("o.json")}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find(shadow + ": line 1: a key that is not a settings name"), std::string::npos)
        << r.out;
    EXPECT_EQ(r.out.find("SECRET"), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("root"), std::string::npos) << r.out;
  }
  // Nested keys too; a settings name that is unknown is still named (it is the user's typo).
  const std::string nested = tmp.write("nested.yaml", "platform:\n  \"a b\": 1\n");
  EXPECT_NE(run("config show robot --file " + nested).out.find("line 2: a key that is not"),
            std::string::npos);
  const std::string typo = tmp.write("typo.yaml", "platform:\n  mas_kg: 1.8\n");
  EXPECT_NE(run("config show robot --file " + typo).out.find("platform.mas_kg: unknown field"),
            std::string::npos);
}

TEST_F(Planned, SimulatorSettingsThatWouldHangAreRefused) {
  const TempDir tmp;
  const std::string sim = tmp.write("settle.yaml", "settle_s: 1e6\n");
  expectInputError(
      run("simulate " + planned() + " --sim " + sim + " --out " + tmp.file("o.json"), 60),
      "settle_s", "settle_s 1e6");
  const std::string mass = tmp.write("mass.yaml", "object_mass_max_kg: 1e308\n");
  expectInputError(run("simulate " + planned() + " --sim " + mass + " --out " + tmp.file("o.json")),
                   "object_mass_max_kg", "object mass 1e308");
}

// ------------------------------------------------------------------ outputs and inputs

// Issue 22 items 4, 5 and 12: an output equal to an input (the same file after links, hard links
// included) or to another output used to replace it with exit 0. One rule for every command
// (the CLI's files hook, talon::refuseOverlappingFiles), the batch list and the shipped
// defaults; nothing is changed.
TEST_F(Planned, AnOutputNeverReplacesAnInputOrAnotherOutput) {
  const TempDir tmp;
  const std::string t = tmp.file("t.json");
  std::filesystem::copy_file(planned(), t);
  std::filesystem::create_hard_link(t, tmp.file("hard.json"));
  std::filesystem::create_symlink(t, tmp.file("soft.json"));
  std::filesystem::copy_file(kSource + "/config/sim.yaml", tmp.file("s.yaml"));
  std::filesystem::copy_file(kOffline, tmp.file("p.safetensors"));
  const std::string before = tmp.read("t.json"), sim_before = tmp.read("s.yaml");
  for (const std::string& args : std::vector<std::string>{
           "simulate @/t.json --out @/t.json", "simulate @/t.json --log @/t.json --out @/o.json",
           "simulate @/t.json --out @/hard.json", "simulate @/soft.json --out @/t.json",
           "simulate @/t.json --sim @/s.yaml --out @/s.yaml",
           "plan --condition " + kCondition + " --init @/t.json --out @/t.json",
           "plan --condition " + kCondition + " --prior @/p.safetensors --out @/p.safetensors",
           "simulate @/t.json --out " + kSource + "/config/sim.yaml"}) {
    const CliRun r = run(inTemp(args, tmp));
    expectInputError(r, "never replaces an input", args);
  }
  expectInputError(run(inTemp("simulate @/t.json --out @/x.json --log @/x.json", tmp)),
                   "are the same file", "--out = --log");
  expectInputError(run(inTemp("simulate @/t.json --out --plot", tmp)), "looks like an option",
                   "--out --plot");
  // The batch list: an outcome over a listed trajectory, over the list itself.
  tmp.write("b1.txt", tmp.file("t.json") + " 3 " + tmp.file("t.json") + "\n");
  expectInputError(run(inTemp("simulate --batch @/b1.txt", tmp)), "never replaces an input",
                   "batch outcome = trajectory");
  tmp.write("b2.txt", tmp.file("t.json") + " 3 " + tmp.file("b2.txt") + "\n");
  expectInputError(run(inTemp("simulate --batch @/b2.txt", tmp)), "never replaces an input",
                   "batch outcome = list");
  EXPECT_EQ(tmp.read("t.json"), before);
  EXPECT_EQ(tmp.read("s.yaml"), sim_before);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
  EXPECT_FALSE(std::filesystem::exists(tmp.file("x.json")));
  EXPECT_FALSE(std::filesystem::exists(tmp.file("--plot")));
}

// The helper session's probe after the first fixes (docs/RELIABILITY.md, D1-D5): a batch
// outcome over the call's settings file, the log a plot alone implied (P.csv), a plot name
// without .png (matplotlib adds it), a frame over an input in the frames folder. (A default
// settings file is an input through the same rule; the test does not aim at the repository's
// own config/, which a regressed binary run against it would replace.)
TEST_F(Planned, NoOutputReplacesASettingsFileAnImpliedFileOrAnInputAmongTheFrames) {
  const TempDir tmp;
  std::filesystem::copy_file(planned(), tmp.file("t.json"));
  std::filesystem::copy_file(kSource + "/config/sim.yaml", tmp.file("s.yaml"));
  const std::string sim_before = tmp.read("s.yaml");
  tmp.write("b.txt", tmp.file("t.json") + " 1 " + tmp.file("s.yaml") + "\n");
  expectInputError(run(inTemp("simulate --batch @/b.txt --sim @/s.yaml", tmp)),
                   "never replaces an input", "batch outcome = --sim");
  EXPECT_EQ(tmp.read("s.yaml"), sim_before);
  // A plot alone writes no log beside it; a trajectory named like that log is untouched.
  std::filesystem::copy_file(planned(), tmp.file("tt.png.csv"));
  const std::string tt_before = tmp.read("tt.png.csv");
  const CliRun plot = run(inTemp("simulate @/tt.png.csv --out @/o.json --plot @/tt.png", tmp), 120);
  EXPECT_EQ(plot.exit_code, 0) << plot.out;
  EXPECT_EQ(tmp.read("tt.png.csv"), tt_before);
  EXPECT_TRUE(std::filesystem::exists(tmp.file("tt.png")));
  for (const auto& entry : std::filesystem::directory_iterator(tmp.path()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos)
        << entry.path();  // no scratch left
  expectInputError(
      run(inTemp("plan --condition " + kCondition + " --out @/p.json --plot @/init", tmp)),
      "give a .png file name", "--plot without .png");
  std::filesystem::create_directory(tmp.file("fr"));
  std::filesystem::copy_file(planned(), tmp.file("fr/frame_+00861.ppm"));
  expectInputError(run(inTemp("simulate @/fr/frame_+00861.ppm --out @/o2.json --frames @/fr", tmp)),
                   "holds the input", "frames folder holding the trajectory");
  EXPECT_EQ(tmp.read("fr/frame_+00861.ppm"), tt_before);
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o2.json")));
}

// Errors about a file that is not what it should be never quote it (X1, X2 of the probe).
TEST_F(Planned, ErrorsAboutAWrongFileDoNotQuoteIt) {
  const TempDir tmp;
  const std::string shadow = tmp.write("shadow", "root:$6$SECRETHASHabc:19000:0:99999:7:::\n");
  const std::string secret = tmp.write("s.json", "{\"password\": \"hunter2-SECRET-VALUE\x01\"}");
  for (const std::string& args :
       {"view " + planned() + " --rollout " + shadow + " --out " + tmp.file("v.html"),
        "simulate " + secret + " --out " + tmp.file("o.json"),
        "view " + planned() + " --outcome " + secret + " --out " + tmp.file("v.html"),
        "plan --condition " + kCondition + " --init " + secret + " --out " + tmp.file("p.json")}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
    EXPECT_EQ(r.out.find("SECRET"), std::string::npos) << args << ": " << r.out;
  }
}

// ------------------------------------------------------------------ trajectory files

TEST_F(Planned, TrajectoryFilesThatWouldHangOrLieAreRefused) {
  const TempDir tmp;
  const std::string out = " --out " + tmp.file("o.json");
  for (const double rate : {0.0, 1e-4, -5.0, 1e9}) {
    nlohmann::json j = plannedJson();
    j["samples"]["rate_hz"] = rate;
    writeJson(tmp.file("rate.json"), j);
    expectInputError(run("simulate " + tmp.file("rate.json") + out, 60), "rate_hz",
                     "rate " + std::to_string(rate));
  }
  nlohmann::json grasp = plannedJson();
  grasp["grasp_time"] = -1.0;
  writeJson(tmp.file("grasp.json"), grasp);
  expectInputError(run("simulate " + tmp.file("grasp.json") + out), "grasp_time",
                   "negative grasp time");
  nlohmann::json huge = plannedJson();
  huge["z"][0] = 1e308;
  writeJson(tmp.file("huge.json"), huge);
  expectInputError(run("simulate " + tmp.file("huge.json") + out), "max_waypoint_m", "1e308 state");
  nlohmann::json types = plannedJson();
  types["format"] = 5;
  writeJson(tmp.file("types.json"), types);
  expectInputError(run("simulate " + tmp.file("types.json") + out), "not a Talon trajectory",
                   "format of the wrong type");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
}

TEST_F(Planned, InitialGuessesThatWouldHangOrGiveNanAreRefused) {
  const TempDir tmp;
  const std::string plan = "plan --condition " + kCondition + " --out " + tmp.file("o.json");
  auto guess = [&](const std::string& name, int index, double value) {
    nlohmann::json j = plannedJson();
    j["z"][index] = value;
    writeJson(tmp.file(name), j);
    return tmp.file(name);
  };
  const int duration = 30;  // the first duration entry (6 pieces x 5 waypoint entries before)
  expectInputError(run(plan + " --init " + guess("long.json", duration, 1e6), 60), "max_duration_s",
                   "1e6 s piece");
  expectInputError(run(plan + " --init " + guess("huge.json", 0, 1e200)), "max_waypoint_m",
                   "1e200 waypoint");
  expectInputError(run(plan + " --init " + guess("tiny.json", duration, 1e-9)), "minimum",
                   "singular MINCO");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
}

TEST(HostileCondition, APriorPlanChecksTheEndpointsLikeTheHeuristic) {
  const TempDir tmp;
  const CliRun r = run("plan --start 0,0,-2 --end 1.5,0,1.3 --init prior --prior " + kOffline +
                       " --out " + tmp.file("o.json"));
  expectInputError(r, "start is inside an obstacle", "start below the ground");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
}

// ------------------------------------------------------------------ numbers on the command line

TEST(HostileNumbers, EveryNumericOptionIsStrict) {
  const TempDir tmp;
  const char* bad[] = {
      "plan --condition 0x10,0,0.5,1.5,0,0.5 --out @/o.json",
      "plan --condition -1.5,0,0.5,1.5,0,0.5e --out @/o.json",
      "simulate @/t.json --seed -1 --out @/o.json",
      "simulate @/t.json --seed 3x --out @/o.json",
      "simulate @/t.json --seed 0x10 --out @/o.json",
      "evolve --from x --selected -5 --out @/m.safetensors",
      "calibrate --sigma nan",
      "calibrate --sigma -1 --write",
      "calibrate --conditions 1e3",
      "dataset offline --conditions 10 --jobs abc --out @/d.h5",
      "robot ik --point 1e999,0,0",
      // Issue 22, item 12: a number is the digits as given, no blanks or '+' for integers;
      // bounded work and a start the simulator can fly from.
      "simulate @/t.json --seed ' 3' --out @/o.json",
      "simulate @/t.json --seed +3 --out @/o.json",
      "dataset offline --conditions '10 ' --out @/d.h5",
      "experiment landscape --cluster-radius -1 --out @/l",
      "experiment landscape --cluster-radius 0 --out @/l",
      "experiment landscape --inits 2000000000 --out @/l",
      "sim export-mjcf --start 1e308,0,0 --out @/m.xml",
      "sim export-mjcf --start 0,0,-5 --out @/m.xml",
      "sim export-mjcf --start 0,0,0.2 --out @/m.xml",
      // Stop 31 (probe 515): the platform in the table, and the arm hanging into it.
      "sim export-mjcf --start 0,0,0.5 --out @/m.xml",
      "sim export-mjcf --start 0,0,0.9 --out @/m.xml",
      // The probe's C2 / H1: counts of conditions that allocated 100 GB or ran unbounded.
      "dataset offline --conditions 2000000000 --out @/d2.h5",
      "bench plan --conditions 200000000",
      "bench deploy --conditions 2000000000",
      "calibrate --conditions 2000000000",
      "plan --deploy --init heuristic --condition -1.5,0,0.5,1.5,0,0.5 --out @/o.json",
  };
  for (const char* args : bad) {
    const CliRun r = run(inTemp(args, tmp));
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
    EXPECT_EQ(countLines(r.out), 1) << args << ": " << r.out;
  }
  // Nothing written by any of them: no file, and no folder (a study makes its output folder
  // before its settings are read; a refused one is removed again, stop 31).
  for (const auto& entry : std::filesystem::recursive_directory_iterator(tmp.path()))
    ADD_FAILURE() << "left behind: " << entry.path();
  // The option parser's own errors share the exit code.
  EXPECT_EQ(run("plan --no-such-option").exit_code, 2);
  EXPECT_EQ(run("no-such-command").exit_code, 2);
}

// ------------------------------------------------------------------ files and processes

TEST_F(Planned, SpecialFilesAreNeverReplaced) {
  const TempDir tmp;
  const std::string target = tmp.write("target.txt", "keep me");
  ASSERT_EQ(symlink(target.c_str(), tmp.file("link.json").c_str()), 0);
  ASSERT_EQ(mkfifo(tmp.file("fifo.json").c_str(), 0600), 0);
  for (const char* name : {"link.json", "fifo.json"}) {
    const CliRun r =
        run("simulate " + planned() + " --out " + tmp.file(name), 60);  // a FIFO must not block
    expectInputError(r, "not a regular file", name);
  }
  struct stat st {};
  ASSERT_EQ(lstat(tmp.file("link.json").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  ASSERT_EQ(lstat(tmp.file("fifo.json").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(tmp.read("target.txt"), "keep me");
  // A socket, and (as root, as in CI) a device node made in the temporary folder with the
  // numbers of /dev/null: never the real /dev/null, which a regressed or older binary would
  // replace.
  const int sock = socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(sock, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string sock_path = tmp.file("sock.json");
  ASSERT_LT(sock_path.size(), sizeof(address.sun_path));
  std::copy(sock_path.begin(), sock_path.end(), address.sun_path);
  ASSERT_EQ(bind(sock, reinterpret_cast<sockaddr*>(&address), sizeof(address)), 0);
  expectInputError(run("simulate " + planned() + " --out " + sock_path), "a socket", "socket");
  close(sock);
  if (geteuid() == 0) {
    ASSERT_EQ(mknod(tmp.file("null.json").c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
    expectInputError(run("simulate " + planned() + " --out " + tmp.file("null.json")), "a device",
                     "device node");
    ASSERT_EQ(lstat(tmp.file("null.json").c_str(), &st), 0);
    EXPECT_TRUE(S_ISCHR(st.st_mode));
  }
}

// Atomic writes keep the usual modes: 0666 minus the umask for a new file (mkstemp's 0600 is
// not passed on), the old mode for a replaced one.
TEST_F(Planned, OutputsGetTheUsualFileMode) {
  const TempDir tmp;
  const mode_t mask = umask(0);
  umask(mask);
  ASSERT_EQ(run("simulate " + planned() + " --out " + tmp.file("o.json")).exit_code, 0);
  struct stat st {};
  ASSERT_EQ(stat(tmp.file("o.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
  ASSERT_EQ(chmod(tmp.file("o.json").c_str(), 0640), 0);
  ASSERT_EQ(run("simulate " + planned() + " --out " + tmp.file("o.json")).exit_code, 0);
  ASSERT_EQ(stat(tmp.file("o.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
}

TEST_F(Planned, OutputsAreCheckedBeforeTheWork) {
  const TempDir tmp;
  const CliRun dataset =
      run("dataset offline --conditions 400 --out " + tmp.file("nosuch/d.h5"), 20);
  expectInputError(dataset, "does not exist", "dataset into a missing folder");
  const CliRun log = run("simulate " + planned() + " --out " + tmp.file("o.json") + " --log " +
                         tmp.file("nosuch/l.csv"));
  expectInputError(log, "nosuch", "log into a missing folder");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
  // A failed initialization writes nothing.
  const CliRun init = run("plan --start 0,0,0.5 --end 1.5,0,1.3 --out " + tmp.file("p.json"));
  EXPECT_EQ(init.exit_code, 2) << init.out;
  EXPECT_FALSE(std::filesystem::exists(tmp.file("p.json")));
}

TEST_F(Planned, PlotFileNamesAreNotShellCode) {
  const TempDir tmp;
  const std::string quoted = tmp.file("it's a plot.png");
  const CliRun r = run("plan --condition " + kCondition + " --out " + tmp.file("o.json") +
                       " --plot \"" + quoted + "\"");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(std::filesystem::exists(quoted)) << r.out;
  const std::string crafted = tmp.file("x'; touch " + tmp.file("PWNED") + "; echo '.png");
  run("plan --condition " + kCondition + " --out " + tmp.file("o2.json") + " --plot \"" + crafted +
      "\"");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("PWNED")));
}

TEST_F(Planned, ABatchRefusesTwoLinesWithOneOutcomeFile) {
  const TempDir tmp;
  const std::string list = tmp.write("list.txt", planned() + " 1 " + tmp.file("o.json") + "\n" +
                                                     planned() + " 2 " + tmp.file("o.json") + "\n");
  expectInputError(run("simulate --batch " + list), "already written by an earlier line",
                   "duplicate outcome");
  EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json")));
}

// Fuzzer finding: a line of blanks made a job without a trajectory.
TEST_F(Planned, ABatchSkipsBlankLines) {
  const TempDir tmp;
  const std::string list =
      tmp.write("list.txt", " \n\t\n# comment\n  " + planned() + " 1 " + tmp.file("o.json") + "\n");
  const CliRun r = run("simulate --batch " + list);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("1 rollouts"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(tmp.file("o.json")));
}

TEST_F(Planned, ANotUsablePlanExitsWithOne) {
  // A robot whose speed bound the trajectory must break: the plan is written, not usable.
  const TempDir tmp;
  const std::string slow = tmp.write("slow.yaml", "limits:\n  speed_max_m_s: 0.2\n");
  const CliRun r =
      run("plan --condition " + kCondition + " --robot " + slow + " --out " + tmp.file("o.json"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("not usable"), std::string::npos) << r.out;
  ASSERT_TRUE(std::filesystem::exists(tmp.file("o.json")));
  EXPECT_FALSE(readJson(tmp.file("o.json"))["usable"].get<bool>());
}

// Stop 31 (review of issue 22): simulate killed between the renames of its outputs left the
// outcome without its log and plot. Killed at each rename in turn, it leaves the outcome only
// beside every other output.
TEST_F(Planned, SimulateKilledBetweenItsRenamesLeavesNoOutcomeWithoutItsLog) {
  const TempDir tmp;
  const std::string args = "simulate " + planned() + " --seed 3 --out " + tmp.file("o.json") +
                           " --log " + tmp.file("l.csv");
  bool finished = false;
  for (int n = 1; n <= 4 && !finished; ++n) {
    std::filesystem::remove(tmp.file("o.json"));
    std::filesystem::remove(tmp.file("l.csv"));
    const CliRun r = talon::test::runTalon(args, 120, "TALON_KILL_AT_WRITE=" + std::to_string(n));
    finished = r.exit_code == 0;
    if (std::filesystem::exists(tmp.file("o.json"))) {
      EXPECT_TRUE(std::filesystem::exists(tmp.file("l.csv"))) << "killed at write " << n;
    }
    if (!finished) {
      EXPECT_FALSE(std::filesystem::exists(tmp.file("o.json"))) << "killed at write " << n;
    }
  }
  EXPECT_TRUE(finished);
}

// ------------------------------------------------------------------ interrupted evolution

// Kills `evolve` (small configuration) with SIGKILL at each of its atomic writes in turn
// (TALON_KILL_AT_WRITE) and resumes it: every resumed model equals the uninterrupted one.
TEST(FaultInjection, EvolveKilledAtEveryWriteResumesToTheSameModel) {
  const TempDir tmp;
  const std::string common = "evolve --from " + kOffline + " --evolution " + kSource +
                             "/config/evolution-small.yaml --jobs 2 --out ";
  const CliRun whole = run(common + tmp.file("whole.safetensors"), 300);
  ASSERT_EQ(whole.exit_code, 0) << whole.out;
  const talon::learn::SafeTensors reference =
      talon::learn::SafeTensors::load(tmp.file("whole.safetensors"));
  int kills = 0;
  for (int n = 1; n <= 20; ++n) {
    const std::string out = tmp.file("k" + std::to_string(n) + ".safetensors");
    const CliRun killed =
        talon::test::runTalon(common + out, 300, "TALON_KILL_AT_WRITE=" + std::to_string(n));
    if (killed.exit_code == 0) break;  // the run finished before its N-th write
    ASSERT_EQ(killed.exit_code, 128 + SIGKILL) << "write " << n << ": " << killed.out;
    ASSERT_FALSE(std::filesystem::exists(out));
    ++kills;
    const CliRun resumed = run(common + out, 300);
    ASSERT_EQ(resumed.exit_code, 0) << "kill at write " << n << ": " << resumed.out;
    const talon::learn::SafeTensors model = talon::learn::SafeTensors::load(out);
    for (const auto& [name, tensor] : reference.tensors)
      EXPECT_EQ(model.tensors.at(name).values, tensor.values)
          << "kill at write " << n << ", tensor " << name;
  }
  EXPECT_GE(kills, 6);  // two rounds x (prior, buffer, manifest) at least
}

}  // namespace
