// Q1 flies a plan only when it passed: a plan that fails the pass test is an analytical
// failure of its scene (the paper keeps every numerical failure in the denominator), counted
// apart from the physical ones.
#include "talon/experiments/init_comparison.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace talon::experiments {
namespace {

// The heuristic's guess, with every duration 50 s for about half the conditions (by the
// condition itself, so the same in every call): the optimizer refuses such a guess (longer than
// max_duration_s), so that plan fails the pass test.
class HalfRefused final : public planner::Initializer {
 public:
  HalfRefused(std::unique_ptr<planner::Initializer> base, traj::ZLayout layout)
      : base_(std::move(base)), layout_(layout) {}
  std::string name() const override { return "half_refused"; }
  planner::InitResult initialize(const scene::Condition& c, Rng* rng) const override {
    planner::InitResult r = base_->initialize(c, rng);
    if (r.ok && std::fmod(std::abs(c.vector()[1]) * 1000.0, 2.0) < 1.0)
      layout_.durations(r.z).setConstant(50.0);
    return r;
  }

 private:
  std::unique_ptr<planner::Initializer> base_;
  traj::ZLayout layout_;
};

TEST(InitComparison, OnlyPassingPlansAreFlown) {
  const deploy::Session session;
  const planner::Pipeline& pipeline = session.pipeline();
  const HalfRefused perturbed(pipeline.heuristic(), pipeline.layout());
  const int n = 10;
  const InitComparison c =
      compareInitializers(session, {{"wild", &perturbed}}, 900, n, 2, {}, true);
  ASSERT_EQ(c.outcomes.size(), 1u);
  const std::vector<planner::PlanResult> plans =
      planner::planConditions(pipeline, perturbed, 900, n, 2);
  int flown = 0, refused = 0;
  for (int k = 0; k < n; ++k) {
    const sim::Outcome& o = c.outcomes[0][k];
    if (plans[k].passed()) {
      EXPECT_NE(o.failure, sim::Failure::kNotFlown) << k;
      EXPECT_GT(o.simulated_s, 0.0) << k;
      ++flown;
    } else {
      EXPECT_EQ(o.failure, sim::Failure::kNotFlown) << k;
      EXPECT_FALSE(o.complete());
      EXPECT_EQ(o.simulated_s, 0.0);
      ++refused;
    }
  }
  EXPECT_EQ(refused, n - c.summaries[0].passed);
  EXPECT_GE(flown, 1);
  EXPECT_GE(refused, 1);
  const nlohmann::ordered_json j = comparisonJson(c, 900, 1.0);
  EXPECT_EQ(j["methods"]["wild"]["execution"]["analytical_failures"].get<int>(), refused);
}

// The paired count: scene by scene, which method's plan completes (constructed outcomes).
TEST(InitComparison, PairedOutcomesCountTheScenesThatDiffer) {
  InitComparison c;
  c.methods = {"a", "b"};
  c.summaries.resize(2);
  for (planner::PlanSummary& s : c.summaries) {
    s.conditions = 4;
    s.passed = 3;
  }
  auto outcome = [](bool complete, bool flown) {
    sim::Outcome o;
    o.events = {complete, complete, complete};
    o.failure =
        complete ? sim::Failure::kNone : (flown ? sim::Failure::kDropped : sim::Failure::kNotFlown);
    return o;
  };
  c.outcomes = {
      {outcome(true, true), outcome(true, true), outcome(false, true), outcome(false, false)},
      {outcome(true, true), outcome(false, true), outcome(true, true), outcome(false, false)}};
  const nlohmann::ordered_json j = comparisonJson(c, 900, 1.0);
  ASSERT_EQ(j["paired"].size(), 1u);
  EXPECT_EQ(j["paired"][0]["differ"].get<int>(), 2);
  EXPECT_EQ(j["paired"][0]["only_a_complete"].get<int>(), 1);
  EXPECT_EQ(j["paired"][0]["only_b_complete"].get<int>(), 1);
  // a: 3 flown (one not passed), 2 complete -> 1 of 3 passed plans failed physically.
  EXPECT_NEAR(j["methods"]["a"]["execution"]["physical_failures_of_passed"]["rate"].get<double>(),
              1.0 / 3.0, 1e-12);
  EXPECT_NE(comparisonMarkdown(c).find("a / b 2 (1 only a, 1 only b)"), std::string::npos)
      << comparisonMarkdown(c);
}

TEST(InitComparison, MeanCostAndPairedDifferencesOnTheSameConditions) {
  InitComparison c;
  c.methods = {"a", "b"};
  c.summaries.resize(2);
  c.summaries[0].conditions = c.summaries[1].conditions = 4;
  c.summaries[0].objectives = {10, 12, 14, 16};
  c.summaries[0].iteration_counts = {100, 120, 140, 160};
  c.summaries[1].objectives = {9, 11, 12, 14};  // b - a: -1, -1, -2, -2
  c.summaries[1].iteration_counts = {30, 40, 50, 60};
  nlohmann::ordered_json j = comparisonJson(c, 900, 1.0);
  EXPECT_DOUBLE_EQ(j["methods"]["a"]["mean_objective"]["mean"].get<double>(), 13.0);
  EXPECT_DOUBLE_EQ(j["methods"]["b"]["mean_iterations"]["mean"].get<double>(), 45.0);
  ASSERT_EQ(j["paired_differences"].size(), 1u);
  const auto& d = j["paired_differences"][0];
  EXPECT_DOUBLE_EQ(d["objective"]["mean"].get<double>(), -1.5);
  // s = sqrt(1/3): the interval is -1.5 +- 1.96 sqrt(1/3) / 2.
  const double half = 1.96 * std::sqrt(1.0 / 3.0) / 2.0;
  EXPECT_NEAR(d["objective"]["ci95"][0].get<double>(), -1.5 - half, 1e-12);
  EXPECT_DOUBLE_EQ(d["iterations"]["mean"].get<double>(), -85.0);
  EXPECT_NE(comparisonMarkdown(c).find("| b - a | -1.50 ["), std::string::npos)
      << comparisonMarkdown(c);
  // With an initialization failure the lists no longer align by condition: no pairing.
  c.summaries[1].init_failures = 1;
  c.summaries[1].objectives.pop_back();
  c.summaries[1].iteration_counts.pop_back();
  j = comparisonJson(c, 900, 1.0);
  EXPECT_FALSE(j.contains("paired_differences"));
}

}  // namespace
}  // namespace talon::experiments
