#include "talon/experiments/grasp_cost.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "talon/core/rng.h"
#include "talon/sim/settings.h"

namespace talon::experiments {
namespace {

// Integrated gradients are complete: the contributions sum to the score change (up to the
// midpoint rule's error, which shrinks with the steps).
TEST(GraspCostExperiment, AttributionSumsToTheScoreChange) {
  const critic::Critic critic = critic::Critic::load(critic::defaultCriticModelPath());
  const critic::ScoreSettings score;
  Rng rng(5);
  const VecX& mean = critic.featureMean();
  const VecX& sd = critic.featureStd();
  for (int trial = 0; trial < 3; ++trial) {
    VecX a(mean.size()), b(mean.size());
    for (int k = 0; k < a.size(); ++k) {
      a[k] = mean[k] + sd[k] * rng.normal();
      b[k] = mean[k] + sd[k] * rng.normal();
    }
    const double change =
        critic.evaluate(b, score, false).score - critic.evaluate(a, score, false).score;
    const VecX attr64 = scoreAttribution(critic, score, a, b, 64);
    EXPECT_NEAR(attr64.sum(), change, 2e-3 * std::max(1.0, std::abs(change))) << trial;
    const VecX attr4 = scoreAttribution(critic, score, a, b, 4);
    EXPECT_GT(std::abs(attr4.sum() - change) + 1e-12, std::abs(attr64.sum() - change)) << trial;
    // No change in a feature, no contribution from it.
    b[10] = a[10];
    EXPECT_EQ(scoreAttribution(critic, score, a, b, 8)[10], 0.0);
  }
}

// Every feature that moves with z belongs to exactly one documented group; the condition to none.
TEST(GraspCostExperiment, FeatureGroupsCoverTheMovingFeatures) {
  const critic::FeatureLayout f{36};
  std::vector<int> group_of;
  const std::vector<std::string> names = featureGroups(f, &group_of);
  ASSERT_EQ(static_cast<int>(group_of.size()), 90);
  EXPECT_EQ(names.size(), 20u);
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ(group_of[k], -1);
  std::set<int> used;
  for (int k = 6; k < 90; ++k) {
    ASSERT_GE(group_of[k], 0);
    ASSERT_LT(group_of[k], 20);
    used.insert(group_of[k]);
  }
  EXPECT_EQ(used.size(), 20u);
  EXPECT_EQ(names[group_of[f.z() + 3]], "arm waypoints");       // waypoint 1, ^D p_e.x
  EXPECT_EQ(names[group_of[f.z() + 30]], "segment durations");  // T_1
  EXPECT_EQ(names[group_of[f.phi(0) + 4]], "pre: platform velocity");
  EXPECT_EQ(names[group_of[f.phi(2) + 14]], "post: arm velocity");
}

// Two scenes end to end: both formulations start from the same prediction, PVO passes its
// requirements, the records and the paired counts agree with each other.
TEST(GraspCostExperiment, RunsBothFormulationsFromTheSameInitialization) {
  const deploy::Session session;
  const auto cost = session.learnedCost();
  const critic::ScoreSettings& score = session.criticSettings().score;
  const auto scenes = runGraspCost(session, session.prior(), 2, 1100, 2);
  ASSERT_EQ(scenes.size(), 2u);
  for (const GraspCostScene& s : scenes) {
    EXPECT_TRUE(s.pvo.planned && s.eac.planned);
    EXPECT_TRUE(s.pvo.passed);
    EXPECT_EQ(s.pvo.features.size(), 90);
    // Same condition and initialization: the condition block of Psi is identical.
    EXPECT_EQ((s.pvo.features.head<6>() - s.eac.features.head<6>()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(s.eac.iterations, 0);
    for (int h = 0; h < 3; ++h)
      EXPECT_LE(s.eac.scores[h], 0.0);
  }
  const nlohmann::ordered_json j = graspCostJson(scenes, *cost, score, 1100);
  int recovered = 0, harmed = 0, complete = 0;
  for (const auto& r : j["per_scene"]) {
    const bool a = r["pvo"]["complete"], b = r["eac"]["complete"];
    recovered += !a && b;
    harmed += a && !b;
    complete += a;
  }
  EXPECT_EQ(j["recovered"].get<int>(), recovered);
  EXPECT_EQ(j["harmed"].get<int>(), harmed);
  EXPECT_NEAR(j["pvo"]["complete"]["rate"].get<double>(), complete / 2.0, 1e-12);
  EXPECT_NE(graspCostMarkdown(j).find("EAC cost"), std::string::npos);
}

}  // namespace
}  // namespace talon::experiments
