// End-to-end tests of the critic commands: label collection killed at every write resumes to
// the same dataset, training on it, the deployed planner and the selection study, and refusals
// of bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>

#include "cli_run.h"
#include "talon/experiments/critic_labels.h"
#include "temp_dir.h"

namespace {

using talon::test::CliRun;
using talon::test::runTalon;
using talon::test::TempDir;

const std::string kSource = TALON_SOURCE_DIR;

// A small collection: 4 scenes in chunks of 2 (critic-small config of the test).
std::string labels(const TempDir& tmp, const std::string& out, int scenes = 4) {
  return "--quiet dataset critic --scenes " + std::to_string(scenes) +
         " --seed 5 --jobs 2 --critic-config " + tmp.file("critic.yaml") + " --out " + out;
}

TempDir& fixture() {
  static TempDir tmp;
  static bool made = false;
  if (!made) {
    tmp.write("critic.yaml",
              "labels: {scenes_per_chunk: 2, gaussian_scales: [0.5]}\n"
              "train: {max_epochs: 3, patience: 2}\n");
    made = true;
  }
  return tmp;
}

// Killed at each atomic write (chunk files, the merged file), every resumed run ends with the
// dataset of the uninterrupted one.
TEST(CriticCli, LabelCollectionKilledAtEveryWriteResumesToTheSameDataset) {
  TempDir& tmp = fixture();
  const CliRun whole = runTalon(labels(tmp, tmp.file("whole.h5")), 300);
  ASSERT_EQ(whole.exit_code, 0) << whole.out;
  const auto reference = talon::critic::LabelDataset::load(tmp.file("whole.h5"));
  EXPECT_EQ(reference.size(), 4 * 7);
  int kills = 0;
  for (int n = 1; n <= 5; ++n) {
    const std::string out = tmp.file("k" + std::to_string(n) + ".h5");
    const CliRun killed =
        runTalon(labels(tmp, out), 300, "TALON_KILL_AT_WRITE=" + std::to_string(n));
    if (killed.exit_code == 0) break;
    ASSERT_EQ(killed.exit_code, 128 + SIGKILL) << "write " << n << ": " << killed.out;
    ASSERT_FALSE(std::filesystem::exists(out));
    ++kills;
    const CliRun resumed = runTalon(labels(tmp, out), 300);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.out;
    EXPECT_EQ(talon::critic::LabelDataset::load(out).hash(), reference.hash()) << n;
  }
  EXPECT_EQ(kills, 3);  // chunk 0, chunk 1, the merged file
  // A finished collection run again does no work.
  const CliRun again = runTalon(labels(tmp, tmp.file("whole.h5")), 300);
  EXPECT_NE(again.out.find("0 chunk(s) collected now"), std::string::npos) << again.out;
}

// Issue 22 item 8: --restart removed every file whose name starts with "chunk-", a user's
// notes included; it removes only the chunk files the collection writes.
TEST(CriticCli, RestartRemovesOnlyTheCollectionsChunks) {
  TempDir& tmp = fixture();
  const std::string parts = tmp.file("parts-restart");
  std::filesystem::create_directories(parts);
  tmp.write("parts-restart/chunk-important.txt", "my notes\n");
  tmp.write("parts-restart/chunk-1.h5.bak", "a backup\n");
  const CliRun first = runTalon(labels(tmp, tmp.file("r.h5"), 2) + " --parts " + parts, 300);
  ASSERT_EQ(first.exit_code, 0) << first.out;
  ASSERT_TRUE(std::filesystem::exists(parts + "/chunk-000000.h5"));
  const CliRun again =
      runTalon(labels(tmp, tmp.file("r.h5"), 2) + " --parts " + parts + " --restart", 300);
  ASSERT_EQ(again.exit_code, 0) << again.out;
  EXPECT_NE(again.out.find("1 chunk(s) collected now"), std::string::npos) << again.out;
  EXPECT_EQ(tmp.read("parts-restart/chunk-important.txt"), "my notes\n");
  EXPECT_EQ(tmp.read("parts-restart/chunk-1.h5.bak"), "a backup\n");
}

// Train on the labels, plan with the deployed planner, run the selection study; a corrupt
// label file, a prior given as critic and nonsense arguments are refused with exit code 2.
TEST(CriticCli, TrainDeploySelectAndRefusals) {
  TempDir& tmp = fixture();
  const std::string data = tmp.file("train.h5");
  ASSERT_EQ(runTalon(labels(tmp, data, 8), 300).exit_code, 0);  // 56 candidates
  const CliRun train =
      runTalon("--quiet train critic --data " + data + " --out " + tmp.file("c.safetensors") +
                   " --critic-config " + tmp.file("critic.yaml"),
               300);
  ASSERT_EQ(train.exit_code, 0) << train.out;
  EXPECT_TRUE(std::filesystem::exists(tmp.file("c.safetensors.quality.png")));
  const CliRun plan =
      runTalon("plan --deploy --critic " + tmp.file("c.safetensors") +
                   " --start -1.5,0.2,0.9 --end 1.5,-0.3,0.8 --out " + tmp.file("d.json"),
               120);
  EXPECT_TRUE(plan.exit_code == 0 || plan.exit_code == 1) << plan.out;
  EXPECT_NE(plan.out.find("call 0 (online)"), std::string::npos) << plan.out;
  EXPECT_TRUE(std::filesystem::exists(tmp.file("d.json")));
  const CliRun select = runTalon("--quiet eval select --conditions 3 --jobs 2 --critic " +
                                     tmp.file("c.safetensors") + " --out " + tmp.file("s.json"),
                                 300);
  ASSERT_EQ(select.exit_code, 0) << select.out;
  const std::size_t row = select.out.find("| EAC deployed |");
  ASSERT_NE(row, std::string::npos) << select.out;
  const std::string line = select.out.substr(row, select.out.find('\n', row) - row);
  EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 8) << line;  // the header's 7 columns

  std::string bytes = tmp.read("train.h5");
  bytes[bytes.size() / 3] ^= 0x20;
  tmp.write("bad.h5", bytes);
  const CliRun bad = runTalon("--quiet train critic --data " + tmp.file("bad.h5") + " --out " +
                              tmp.file("x.safetensors"));
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("checksum mismatch"), std::string::npos) << bad.out;
  const CliRun wrong = runTalon("plan --deploy --critic " + kSource +
                                "/models/prior-online.safetensors --condition -1.5,0.2,0.5,1.5,"
                                "-0.3,0.4 --out " +
                                tmp.file("w.json"));
  EXPECT_EQ(wrong.exit_code, 2) << wrong.out;
  EXPECT_NE(wrong.out.find("not a Talon critic"), std::string::npos) << wrong.out;
  for (const std::string& args :
       {"dataset critic --scale huge --out " + tmp.file("a.h5"),
        "dataset critic --scenes 0 --out " + tmp.file("a.h5"),
        "dataset critic --scenes 3 --seed 99999999999 --out " + tmp.file("a.h5"),
        "eval select --conditions 0 --out " + tmp.file("a.json")}) {
    const CliRun r = runTalon("--quiet " + args, 60);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.out;
  }
}

}  // namespace
