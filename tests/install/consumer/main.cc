// Plans one grasp with an installed Talon: the default files (found through the installed data
// root), the heuristic initialization, the default condition. Prints J and exits 0 when the
// plan passes and is usable.
#include <cstdio>
#include <memory>

#include "talon/core/paths.h"
#include "talon/planner/pipeline.h"

int main() {
  const talon::planner::Pipeline pipeline = talon::planner::Pipeline::load();
  talon::Vec6 c;
  c << -1.5, 0.2, 0.5, 1.5, -0.3, 0.4;
  const auto init = pipeline.heuristic();
  const talon::planner::PlanResult r = pipeline.plan(talon::scene::Condition::fromVector(c), *init);
  std::printf("data root %s\nJ %.3f passed %d usable %d\n", talon::dataRoot().c_str(),
              r.optimization.objective, r.passed() ? 1 : 0, r.usable() ? 1 : 0);
  return r.passed() && r.usable() ? 0 : 1;
}
