#include "talon/experiments/critic_labels.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/experiments/execution.h"
#include "temp_dir.h"

namespace talon::experiments {
namespace {

using critic::LabelDataset;

class CriticLabelsTest : public ::testing::Test {
 protected:
  // A session whose critic settings collect small chunks of 2 scenes with one Gaussian scale.
  static void SetUpTestSuite() {
    tmp_ = new test::TempDir();
    critic::CriticSettings s = critic::loadCriticSettings(critic::defaultCriticPath());
    s.labels.scenes_per_chunk = 2;
    s.labels.gaussian_scales = {0.5};
    deploy::SessionFiles files;
    files.critic_config = tmp_->write("critic.yaml", critic::CriticSettings::schema().yaml(s, ""));
    session_ = new deploy::Session(files);
    pipeline_ = &session_->pipeline();
  }
  static void TearDownTestSuite() {
    delete session_;
    delete tmp_;
  }
  static LabelJob job(const std::string& parts, int scenes) {
    LabelJob j;
    j.scenes = scenes;
    j.seed = 41;
    j.offline_prior = std::string(TALON_SOURCE_DIR) + "/models/prior-offline.safetensors";
    j.parts = parts;
    j.threads = 2;
    return j;
  }
  static inline test::TempDir* tmp_ = nullptr;
  static inline deploy::Session* session_ = nullptr;
  static inline const planner::Pipeline* pipeline_ = nullptr;
};

// Stopping a rollout once its outcome is decided keeps contact, lift and complete of the full
// rollout on a fixed set of 32 trajectories (heuristic plans and perturbed ones, which fail
// more often), and it does stop some of them early.
TEST_F(CriticLabelsTest, EarlyStopKeepsTheLabelsOfTheFullRollout) {
  const auto heuristic = pipeline_->heuristic();
  planner::Perturbation perturbation;
  perturbation.sigma = 0.25;
  const planner::PerturbedInitializer perturbed(*heuristic, perturbation, pipeline_->layout());
  const int n = 32;
  std::vector<sim::Outcome> full(n), fast(n);
  parallelFor(
      n, 2, [&] { return pipeline_->makeWorkspace(); },
      [&](opt::Workspace& ws, int k) {
        Rng rng = Rng::forStream(77, k);
        const scene::Condition c = pipeline_->sampleCondition(77, k / 2);
        const planner::PlanResult plan = k % 2 == 0
                                             ? pipeline_->plan(c, *heuristic, ws, nullptr, {false})
                                             : pipeline_->plan(c, perturbed, ws, &rng, {false});
        ASSERT_TRUE(plan.planned());
        full[k] = session_->fly(plan, k);
        fast[k] = session_->fly(plan, k, deploy::kDecided);
      });
  int stopped = 0, failed = 0;
  for (int k = 0; k < n; ++k) {
    EXPECT_EQ(fast[k].events, full[k].events) << k;
    EXPECT_FALSE(full[k].stopped_early);
    EXPECT_LE(fast[k].simulated_s, full[k].simulated_s + 1e-12);
    stopped += fast[k].stopped_early;
    failed += !full[k].complete();
  }
  EXPECT_GE(failed, 4);   // the set has failures to decide early ...
  EXPECT_GE(stopped, 2);  // ... and some are
}

// A collection interrupted after some chunks resumes without redoing them; the dataset does
// not depend on the split into processes (ranks) or threads; chunks of other inputs are refused.
TEST_F(CriticLabelsTest, ResumesAndShardsToTheSameDataset) {
  test::TempDir tmp;
  const LabelJob one = job(tmp.file("one"), 5);
  EXPECT_EQ(collectLabels(*session_, one), 3);  // chunks of 2, 2, 1 scenes
  const LabelDataset whole = mergeLabels(*session_, one);
  ASSERT_EQ(whole.size(), 5 * candidatesPerScene(*session_));
  EXPECT_EQ(candidatesPerScene(*session_), 7);
  // Every candidate optimized and flown, labels hierarchical.
  for (int i = 0; i < whole.size(); ++i) {
    EXPECT_EQ(whole.planned(i), 1.0);
    const int contact = critic::index(critic::Head::kFirst),
              lift = critic::index(critic::Head::kSecond),
              complete = critic::index(critic::Head::kComplete);
    EXPECT_LE(whole.labels(i, complete), whole.labels(i, lift));
    EXPECT_LE(whole.labels(i, lift), whole.labels(i, contact));
    EXPECT_EQ(whole.scene(i), i / 7);
  }
  // Resume: one chunk lost (as after a kill before its write), only it is collected again.
  std::filesystem::remove(tmp.file("one/chunk-000001.h5"));
  EXPECT_EQ(collectLabels(*session_, one), 1);
  EXPECT_EQ(mergeLabels(*session_, one).checksum(), whole.checksum());
  // Two ranks with one thread each fill another folder with the same rows.
  LabelJob r0 = job(tmp.file("two"), 5), r1 = r0;
  r0.threads = r1.threads = 1;
  r0.ranks = r1.ranks = 2;
  r1.rank = 1;
  EXPECT_EQ(collectLabels(*session_, r0), 2);
  EXPECT_THROW(mergeLabels(*session_, r0), InputError);  // rank 1 missing
  EXPECT_EQ(collectLabels(*session_, r1), 1);
  EXPECT_EQ(mergeLabels(*session_, r0).checksum(), whole.checksum());
  // A chunk made with another seed is refused, not mixed in.
  LabelJob other = one;
  other.seed = 42;
  EXPECT_THROW(collectLabels(*session_, other), InputError);
  // A corrupt chunk is collected again (with a warning), giving the same rows.
  std::string bytes = tmp.read("one/chunk-000000.h5");
  bytes[bytes.size() / 2] ^= 0x01;
  tmp.write("one/chunk-000000.h5", bytes);
  EXPECT_EQ(collectLabels(*session_, one), 1);
  EXPECT_EQ(mergeLabels(*session_, one).checksum(), whole.checksum());
}

// The merged file round-trips exactly; a flipped byte or a foreign file is refused.
TEST_F(CriticLabelsTest, DatasetFileRoundTripsAndRefusesCorruption) {
  test::TempDir tmp;
  const LabelJob j = job(tmp.file("p"), 1);
  collectLabels(*session_, j);
  const LabelDataset d = mergeLabels(*session_, j);
  d.save(tmp.file("l.h5"));
  const LabelDataset back = LabelDataset::load(tmp.file("l.h5"));
  EXPECT_EQ(back.checksum(), d.checksum());
  EXPECT_EQ(back.hash(), d.hash());
  EXPECT_EQ(back.features.cols(), 90);
  std::string bytes = tmp.read("l.h5");
  bytes[bytes.size() - 100] ^= 0x04;
  tmp.write("bad.h5", bytes);
  EXPECT_THROW(LabelDataset::load(tmp.file("bad.h5")), InputError);
  EXPECT_THROW(LabelDataset::load(std::string(TALON_SOURCE_DIR) + "/models/offline-dataset.h5"),
               InputError);
}

}  // namespace
}  // namespace talon::experiments
