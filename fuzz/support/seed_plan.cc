#include "seed_plan.h"

#include <stdexcept>

namespace talon::fuzz {

scene::Condition seedCondition() {
  return scene::Condition::fromVector(Vec6(-1.5, 0.2, 0.5, 1.5, -0.3, 0.4));
}

planner::PlanResult seedPlan(const planner::Pipeline& pipeline) {
  planner::PlanResult plan = pipeline.plan(seedCondition(), *pipeline.heuristic());
  if (!plan.planned()) throw std::runtime_error("the seed plan failed: " + plan.init.message);
  return plan;
}

planner::TrajectoryFile seedTrajectory(const planner::Pipeline& pipeline, const std::string& path,
                                       double rate_hz) {
  planner::writeTrajectoryFile(path, pipeline, seedPlan(pipeline), rate_hz);
  return planner::readTrajectoryFile(path, pipeline);
}

}  // namespace talon::fuzz
