#include "talon/planner/pipeline.h"

#include <gtest/gtest.h>

#include "talon/core/error.h"
#include "talon/planner/batch.h"

namespace talon::planner {
namespace {

class PipelineTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { pipeline_ = new Pipeline(Pipeline::load()); }
  static void TearDownTestSuite() { delete pipeline_; }
  static std::string prior() {
    return std::string(TALON_SOURCE_DIR) + "/models/prior-online.safetensors";
  }
  static inline Pipeline* pipeline_ = nullptr;
};

// The pipeline's plan is exactly heuristic -> optimize -> inspect, with the stages timed apart.
TEST_F(PipelineTest, PlanIsInitializeOptimizeInspect) {
  const scene::Condition c = pipeline_->sampleCondition(3, 0);
  const auto heuristic = pipeline_->heuristic();
  const PlanResult r = pipeline_->plan(c, *heuristic);
  ASSERT_TRUE(r.planned());

  opt::Workspace ws = pipeline_->makeWorkspace();
  const InitResult guess = heuristic->initialize(c);
  const opt::OptimizationResult direct = opt::optimize(pipeline_->model(), c, guess.z, ws);
  EXPECT_EQ((r.optimization.z - direct.z).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(r.optimization.objective, direct.objective);
  EXPECT_EQ(r.usable(), opt::inspect(pipeline_->model(), c, direct.z, 1e-3).usable);
  EXPECT_TRUE(r.inspected);
  EXPECT_GT(r.timings.init_ms, 0.0);
  EXPECT_GT(r.timings.solve_ms, 0.0);
  EXPECT_GT(r.timings.inspect_ms, 0.0);
  EXPECT_GT(pipeline_->loadMs(), 0.0);
  EXPECT_EQ(r.init.method, "heuristic");
  EXPECT_FALSE(r.init.path_W.empty());

  const PlanResult quick = pipeline_->plan(c, *heuristic, nullptr, {false});
  EXPECT_FALSE(quick.inspected);
  EXPECT_EQ(quick.timings.inspect_ms, 0.0);
}

// The prior is loaded once (outside the plan's init time) and checked against the layout.
TEST_F(PipelineTest, PriorInitializerLoadsOnceAndChecksTheLayout) {
  const auto p = pipeline_->prior(prior());
  EXPECT_GT(p->loadMs(), 0.0);
  const scene::Condition c = pipeline_->sampleCondition(3, 1);
  const PlanResult r = pipeline_->plan(c, *p);
  ASSERT_TRUE(r.planned());
  EXPECT_LT(r.timings.init_ms, p->loadMs());
  EXPECT_EQ(r.init.z.size(), pipeline_->layout().size());
  EXPECT_TRUE(r.passed());
  EXPECT_THROW(PriorInitializer(prior(), traj::ZLayout(5, 2), 6), InputError);
  // A grasp prior (6 condition numbers) for a task with 8.
  EXPECT_THROW(PriorInitializer(prior(), traj::ZLayout(), 8), InputError);
}

// A perturbation is reproducible from its stream and moves only what it says.
TEST_F(PipelineTest, PerturbationsAreReproducible) {
  const auto p = pipeline_->prior(prior());
  const scene::Condition c = pipeline_->sampleCondition(3, 2);
  Perturbation normalized;
  normalized.space = Perturbation::Space::kNormalized;
  normalized.sigma = 0.3;
  const PerturbedInitializer sampler(*p, normalized, pipeline_->layout());
  Rng a = Rng::forStream(9, 1), b = Rng::forStream(9, 1);
  const InitResult x = sampler.initialize(c, &a), y = sampler.initialize(c, &b);
  EXPECT_EQ((x.z - y.z).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((x.z - p->initialize(c).z).norm(), 1e-3);

  Perturbation physical;
  physical.sigma = 0.0;
  physical.duration_log_sigma = 0.0;
  const PerturbedInitializer still(*p, physical, pipeline_->layout());
  EXPECT_EQ((still.initialize(c, &a).z - p->initialize(c).z).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(PerturbedInitializer(*pipeline_->heuristic(), normalized, pipeline_->layout()),
               InternalError);
}

// A failed initialization is a result with its reason, not an exception.
TEST_F(PipelineTest, InitializationFailureIsAResult) {
  const scene::Condition c =
      scene::Condition::of(Vec3(-1.5, 0.0, -5.0), Vec3(1.5, 0.0, 0.5));  // start underground
  const PlanResult r = pipeline_->plan(c, *pipeline_->heuristic());
  EXPECT_FALSE(r.planned());
  EXPECT_FALSE(r.passed());
  EXPECT_FALSE(r.init.message.empty());
}

// The batch gives the same plans on one and on two threads.
TEST_F(PipelineTest, BatchDoesNotDependOnThreads) {
  const auto h = pipeline_->heuristic();
  const auto one = planConditions(*pipeline_, *h, 11, 6, 1, {false});
  const auto two = planConditions(*pipeline_, *h, 11, 6, 2, {false});
  for (int k = 0; k < 6; ++k)
    EXPECT_EQ((one[k].optimization.z - two[k].optimization.z).cwiseAbs().maxCoeff(), 0.0);
  const PlanSummary s = summarize(one);
  EXPECT_EQ(s.conditions, 6);
  EXPECT_EQ(s.init_failures, 0);
  EXPECT_GT(s.passRate(), 0.5);
}

}  // namespace
}  // namespace talon::planner
