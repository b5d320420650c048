/// @file
/// The session: the one object at the end of the flow that every caller (the command line, the
/// Python module, the experiments) plans, deploys and flies with.
///
///     condition --plan(InitSpec)--> PlanResult --fly(seed)--> sim::Outcome
///     condition --deploy()--------> Deployment (attempts + the delivered PlanResult)
///
/// Built once from the files (SessionFiles): the planning pipeline (robot, scene, optimizer,
/// heuristic) and the deploy and simulator settings are loaded at construction; the Online
/// prior, the critic (with its learned grasping cost), the deployed planner and the MuJoCo
/// model are loaded on first use, once, under a lock. Every method is const and thread-safe;
/// a thread that plans many conditions passes its own opt::Workspace. References are sampled
/// at one rate, the simulator's (reference_rate_hz): what is flown, written and returned.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "talon/core/file_io.h"
#include "talon/critic/grasp_cost.h"
#include "talon/critic/settings.h"
#include "talon/deploy/deployed_planner.h"
#include "talon/deploy/settings.h"
#include "talon/learn/prior.h"
#include "talon/planner/pipeline.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/settings.h"
#include "talon/sim/simulator.h"

namespace talon::deploy {

/// The files a session is built from (the repository's defaults, or the installed data).
struct SessionFiles {
  planner::PlannerFiles planner;                            ///< robot, scene, optimizer, heuristic
  std::string prior = learn::defaultOnlinePriorPath();      ///< the Online prior
  std::string critic = critic::defaultCriticModelPath();    ///< the critic model
  std::string critic_config = critic::defaultCriticPath();  ///< its score / cost settings
  std::string deploy_config = defaultDeployPath();          ///< the deployment rule
  std::string sim = sim::defaultSimPath();                  ///< the simulator settings
  /// Every file with its name ("robot"), for checks that an output is none of them.
  std::vector<NamedPath> named() const;
  /// The default files of @p task, by convention: the scene config/scenes/TASK.yaml, for a task
  /// other than the grasp its optimizer settings config/TASK/optimizer.yaml, and the models
  /// shipped for it (models/ for the grasp, models/TASK/ for another task); the robot,
  /// heuristic and simulator settings are shared.
  static SessionFiles forTask(scene::TaskKind task);
};

/// The Offline prior shipped for @p task (models/prior-offline.safetensors for the grasp,
/// models/TASK/prior-offline.safetensors for another task).
std::string defaultOfflinePriorOf(scene::TaskKind task);

/// Where a plan starts.
struct InitSpec {
  enum class Kind {
    kHeuristic,  ///< path search + corridor + time allocation
    kPrior,      ///< the session's Online prior (or the model at `path`)
    kFile,       ///< z of the trajectory file at `path`
    kGiven,      ///< `z0` itself
  };
  Kind kind = Kind::kPrior;
  std::string path;  ///< kPrior: another prior model (empty: the session's); kFile: the file
  VecX z0;           ///< kGiven

  static InitSpec heuristic() { return {Kind::kHeuristic, "", {}}; }
  static InitSpec prior(std::string path = "") { return {Kind::kPrior, std::move(path), {}}; }
  static InitSpec file(std::string path) { return {Kind::kFile, std::move(path), {}}; }
  static InitSpec given(VecX z0) { return {Kind::kGiven, "", std::move(z0)}; }
  /// "heuristic", "prior" or the path of a trajectory file (the command line's --init).
  static InitSpec parse(const std::string& text);
};

/// The deployed planner's result with the plan it delivers.
struct Deployment {
  DeployResult result;       ///< every attempt, the decision, the timings
  planner::PlanResult plan;  ///< the accepted attempt (or the last), inspected at 1 ms
};

/// How a plan is flown (stopped once decided, a log, a frame observer).
using FlyOptions = sim::RunOptions;
/// How label collection and the evaluations fly a candidate: stopped once its labels are decided.
inline const FlyOptions kDecided = [] {
  FlyOptions o;
  o.stop_when_decided = true;
  return o;
}();

/// The session.
class Session {
 public:
  /// Loads the pipeline and the settings files (ConfigError / InputError naming the file).
  explicit Session(SessionFiles files = {});
  /// The same with @p scene in place of the scene file (a mission's leg: its scene is made, not
  /// read; files.planner.scene becomes the scene's source).
  Session(SessionFiles files, scene::Scene scene);
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  ~Session();

  /// Plans @p condition from @p init with the grasping cost @p cost (prescribed PVO terms or
  /// the critic's energy). A guess that cannot be made or optimized is a result (planned()
  /// false, or the optimizer's status invalid_input), never an exception; bad files are.
  planner::PlanResult plan(const scene::Condition& condition, const InitSpec& init,
                           critic::GraspCostKind cost = critic::GraspCostKind::kPvo,
                           opt::Workspace* workspace = nullptr,
                           const planner::PlanOptions& options = {}) const;
  /// The deployed planner on @p condition (`subsec:deployment_generation`).
  Deployment deploy(const scene::Condition& condition,
                    critic::GraspCostKind cost = critic::GraspCostKind::kPvo,
                    opt::Workspace* workspace = nullptr, const DeployOptions& options = {}) const;
  /// Flies the trajectory of (@p condition, @p z) with the scene randomization of @p seed. A
  /// reference the simulator refuses (too long, too far) is the outcome "not_flown".
  sim::Outcome fly(const scene::Condition& condition, const VecX& z, std::uint64_t seed,
                   const FlyOptions& options = {}) const;
  /// The same for a plan (InputError when it has no trajectory).
  sim::Outcome fly(const planner::PlanResult& plan, std::uint64_t seed,
                   const FlyOptions& options = {}) const;

  /// The reference of (@p condition, @p z): what fly() tracks, sampled at referenceRateHz().
  traj::SampledTrajectory reference(const scene::Condition& condition, const VecX& z) const;
  /// The simulator's reference rate [Hz] (sim settings reference_rate_hz).
  double referenceRateHz() const { return sim_settings_.reference_rate_hz; }
  /// Writes the trajectory file of @p plan (samples at the reference rate; @p extra entries,
  /// e.g. the deployment report, added to the document). InputError when @p path is one of the
  /// session's files (refuseOutputOverInput).
  void save(const std::string& path, const planner::PlanResult& plan,
            critic::GraspCostKind cost = critic::GraspCostKind::kPvo,
            const nlohmann::ordered_json& extra = nlohmann::ordered_json::object()) const;
  /// Throws InputError when @p path is one of the files this session reads (robot, scene,
  /// settings, models; talon::refuseOverlappingFiles): an output never replaces them.
  void refuseOutputOverInput(const std::string& path, const std::string& what) const;
  /// Reads and checks a trajectory file planned in this session's scene.
  planner::TrajectoryFile read(const std::string& path) const;
  /// The critic's verdict on (@p condition, @p z): features Psi and, with @p gradient,
  /// dE/dPsi; @p features (may be null) receives Psi, @p jacobian (may be null) dPsi/dz.
  critic::CriticEvaluation judge(const scene::Condition& condition, const VecX& z,
                                 VecX* features = nullptr, bool gradient = false,
                                 MatX* jacobian = nullptr) const;

  /// The planning pipeline of grasping cost @p cost (its model optimizes and inspects).
  const planner::Pipeline& pipeline(critic::GraspCostKind cost = critic::GraspCostKind::kPvo) const;
  /// The session's Online prior.
  const planner::PriorInitializer& prior() const;
  /// The deployed planner of grasping cost @p cost.
  const DeployedPlanner& deployed(critic::GraspCostKind cost = critic::GraspCostKind::kPvo) const;
  /// The simulator (the MuJoCo model is compiled on first use).
  const sim::Simulator& simulator() const;
  /// The critic model and its settings file.
  const critic::Critic& critic() const;
  const critic::CriticSettings& criticSettings() const;
  /// The learned grasping cost (`eq:eac_grasping_cost`).
  std::shared_ptr<const critic::EacGraspCost> learnedCost() const;
  /// An initializer of @p init that outlives the call (a file or another prior is loaded).
  std::unique_ptr<planner::Initializer> initializer(const InitSpec& init) const;

  const SessionFiles& files() const { return files_; }
  const DeploySettings& deploySettings() const { return deploy_settings_; }
  const sim::SimSettings& simSettings() const { return sim_settings_; }

 private:
  struct Lazy;
  SessionFiles files_;
  planner::Pipeline pipeline_;
  DeploySettings deploy_settings_;
  sim::SimSettings sim_settings_;
  std::unique_ptr<Lazy> lazy_;
};

}  // namespace talon::deploy
