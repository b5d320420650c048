/// @file
/// The planning pipeline every command and experiment uses: condition -> initializer ->
/// whole-body optimizer -> 1 ms inspection. Built once from the robot, scene, optimizer and
/// heuristic files (like OCS2's robot interface), it hands out initializers and per-thread
/// workspaces and returns one result value per plan (like Drake's solver results).
#pragma once

#include <memory>
#include <string>

#include "talon/init/heuristic.h"
#include "talon/opt/inspection.h"
#include "talon/opt/optimizer.h"
#include "talon/opt/problem.h"
#include "talon/opt/settings.h"
#include "talon/planner/initializer.h"
#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"

namespace talon::planner {

/// Paths of the pipeline's input files, with the repository defaults.
struct PlannerFiles {
  std::string robot = robot::defaultRobotPath();         ///< robot file
  std::string scene = scene::defaultScenePath();         ///< scene file
  std::string optimizer = opt::defaultOptimizerPath();   ///< optimizer settings + calibration
  std::string heuristic = init::defaultHeuristicPath();  ///< heuristic initializer settings
};

/// Wall time of each stage of one plan [ms].
struct PlanTimings {
  double load_ms = 0.0;     ///< loading models for this plan (0 when loaded before)
  double init_ms = 0.0;     ///< the initializer
  double solve_ms = 0.0;    ///< the optimizer
  double inspect_ms = 0.0;  ///< the 1 ms inspection (0 when skipped)
};

/// What a plan does besides optimizing.
struct PlanOptions {
  bool inspect = true;         ///< run the fine inspection (the "usable" verdict)
  double inspect_dt_s = 1e-3;  ///< its sample spacing [s]
  bool optimize = true;        ///< false: the guess as given (opt::evaluateGuess), not optimized
};

/// The result of one plan.
struct PlanResult {
  scene::Condition condition;            ///< the local condition
  Vec3 start_W = Vec3::Zero();           ///< start platform position, world [m]
  Vec3 end_W = Vec3::Zero();             ///< end platform position, world [m]
  InitResult init;                       ///< the initial guess (or why there is none)
  opt::OptimizationResult optimization;  ///< the optimizer's result (when init.ok)
  opt::TrajectoryReport report;          ///< the inspection (when init.ok and inspected)
  bool inspected = false;                ///< report is filled
  PlanTimings timings;                   ///< per stage

  /// An initial guess was made and optimized.
  bool planned() const { return init.ok; }
  /// J <= tau_J.
  bool passed() const { return init.ok && optimization.passed; }
  /// The inspection found the trajectory usable.
  bool usable() const { return inspected && report.usable; }
};

/// Three lines for people: status, J against tau_J (its penalty part under the penalties test),
/// the inspection's verdict; the grasp errors at t_g; iterations and stage times (and, when the
/// objective has a learned grasp cost, its two terms).
std::string planSummary(const PlanResult& plan, const opt::Calibration& calibration);

/// Throws InputError when @p plan's initial guess was made but could not be optimized (the
/// optimizer's status invalid_input: a z0 of the wrong shape, range or durations), the refusal
/// of `talon plan --init` and of the Python module.
void refuseUnoptimizable(const PlanResult& plan);

/// The pipeline. Immutable after construction and thread-safe; each thread plans with its own
/// workspace (makeWorkspace()).
class Pipeline {
 public:
  Pipeline(robot::RobotParams robot, scene::Scene scene, opt::OptimizerSettings optimizer,
           init::HeuristicSettings heuristic);
  /// Loads and validates every file; throws ConfigError naming the file and the field.
  static Pipeline load(const PlannerFiles& files = {});
  /// This pipeline with @p cost in place of the prescribed grasp terms in the objective
  /// (`eq:eac_grasping_cost`; nullptr restores them).
  Pipeline withGraspCost(std::shared_ptr<const opt::GraspCost> cost) const;
  /// This pipeline with another optimizer iteration limit (the offline dataset's full budget,
  /// the budget study's caps).
  Pipeline withIterationLimit(int max_iterations) const;

  /// A workspace for one thread (the optimizer's buffers).
  opt::Workspace makeWorkspace() const { return opt::Workspace(model_); }

  /// Plans @p condition from @p init in @p workspace; @p rng feeds randomized initializers.
  PlanResult plan(const scene::Condition& condition, const Initializer& init,
                  opt::Workspace& workspace, Rng* rng = nullptr,
                  const PlanOptions& options = {}) const;
  /// The same with a workspace of its own (single plans).
  PlanResult plan(const scene::Condition& condition, const Initializer& init, Rng* rng = nullptr,
                  const PlanOptions& options = {}) const;
  /// Optimizes (and inspects) from an initial guess that is already made.
  PlanResult planFrom(const scene::Condition& condition, const InitResult& guess,
                      opt::Workspace& workspace, const PlanOptions& options = {}) const;

  /// The heuristic initializer of this pipeline.
  std::unique_ptr<Initializer> heuristic() const;
  /// A prior initializer (the model is loaded here, once).
  std::unique_ptr<PriorInitializer> prior(const std::string& path,
                                          const std::string& name = "prior") const;
  /// An initializer from a trajectory file.
  std::unique_ptr<Initializer> fromFile(const std::string& path) const;
  /// Initializer by name: "heuristic", "prior" (with @p prior_path) or a trajectory file path.
  std::unique_ptr<Initializer> initializer(const std::string& which,
                                           const std::string& prior_path) const;

  /// Why @p c cannot be planned ("" when it can): non-finite or far-away coordinates, or a
  /// start or end the condition sampler would reject (inside an obstacle, too low).
  std::string conditionProblem(const scene::Condition& c) const;
  /// The local condition of world start and end positions.
  scene::Condition condition(const Vec3& start_W, const Vec3& end_W) const;
  /// The scene's condition sampler with this robot's clearances: the platform sphere
  /// (collision radius + margin) and the end effector at home (finger clearance + margin).
  scene::ConditionSampler conditionSampler() const;
  /// Condition @p index of the scene's sampler with @p seed (colliding draws rejected; their
  /// number goes to @p rejected when not null).
  scene::Condition sampleCondition(std::uint64_t seed, std::uint64_t index,
                                   int* rejected = nullptr) const;

  /// The problem every plan optimizes (and the inspection checks).
  const opt::ProblemModel& model() const { return model_; }
  const robot::RobotParams& robot() const { return model_.robot(); }
  const scene::Scene& scene() const { return model_.scene(); }
  const opt::OptimizerSettings& optimizer() const { return model_.settings(); }
  const init::HeuristicSettings& heuristicSettings() const { return heuristic_; }
  traj::ZLayout layout() const { return model_.layout(); }
  /// Time load() took [ms] (0 when constructed directly).
  double loadMs() const { return load_ms_; }

 private:
  opt::ProblemModel model_;
  init::HeuristicSettings heuristic_;
  double load_ms_ = 0.0;
};

}  // namespace talon::planner
