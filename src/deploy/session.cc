#include "talon/deploy/session.h"

#include <fmt/format.h>

#include <filesystem>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/paths.h"

namespace talon::deploy {

namespace {
/// models/NAME for the grasp, models/TASK/NAME for another task.
std::string taskModel(scene::TaskKind task, const std::string& name) {
  return task == scene::TaskKind::kGrasp
             ? dataPath("models/" + name)
             : dataPath(fmt::format("models/{}/{}", enumName(task), name));
}
}  // namespace

SessionFiles SessionFiles::forTask(scene::TaskKind task) {
  SessionFiles f;
  f.planner.scene = dataPath(fmt::format("config/scenes/{}.yaml", enumName(task)));
  if (task != scene::TaskKind::kGrasp)
    f.planner.optimizer = dataPath(fmt::format("config/{}/optimizer.yaml", enumName(task)));
  f.prior = taskModel(task, "prior-online.safetensors");
  // A task without a critic model (the place's executions showed no failure worth learning)
  // deploys without one: SessionFiles::critic empty.
  f.critic = taskModel(task, "critic.safetensors");
  if (task != scene::TaskKind::kGrasp && !std::filesystem::exists(f.critic)) f.critic.clear();
  return f;
}

std::string defaultOfflinePriorOf(scene::TaskKind task) {
  return taskModel(task, "prior-offline.safetensors");
}

std::vector<NamedPath> SessionFiles::named() const {
  return {{"robot", planner.robot},
          {"scene", planner.scene},
          {"optimizer", planner.optimizer},
          {"heuristic", planner.heuristic},
          {"prior", prior},
          {"critic", critic},
          {"critic_config", critic_config},
          {"deploy_config", deploy_config},
          {"sim", sim}};
}

InitSpec InitSpec::parse(const std::string& text) {
  if (text.empty()) throw InputError("--init: give 'heuristic', 'prior' or a trajectory file");
  if (text == "heuristic") return heuristic();
  if (text == "prior") return prior();
  return file(text);
}

/// What a session loads on first use. One recursive lock: a deployed planner loads the prior
/// and the critic while it holds it.
struct Session::Lazy {
  std::recursive_mutex mutex;
  std::unique_ptr<planner::PriorInitializer> prior;
  std::unique_ptr<critic::CriticSettings> critic_settings;
  std::unique_ptr<critic::Critic> critic;
  std::shared_ptr<const critic::EacGraspCost> cost;
  std::unique_ptr<planner::Pipeline> learned;
  std::unique_ptr<DeployedPlanner> deployed[2];
  std::unique_ptr<sim::Simulator> simulator;
};

Session::Session(SessionFiles files)
    : files_(std::move(files)),
      pipeline_(planner::Pipeline::load(files_.planner)),
      deploy_settings_(loadDeploySettings(files_.deploy_config)),
      sim_settings_(sim::loadSimSettings(files_.sim)),
      lazy_(std::make_unique<Lazy>()) {}

Session::Session(SessionFiles files, scene::Scene scene)
    : files_(std::move(files)),
      pipeline_(robot::loadRobotParams(files_.planner.robot), std::move(scene),
                opt::loadOptimizerSettings(files_.planner.optimizer),
                init::loadHeuristicSettings(files_.planner.heuristic)),
      deploy_settings_(loadDeploySettings(files_.deploy_config)),
      sim_settings_(sim::loadSimSettings(files_.sim)),
      lazy_(std::make_unique<Lazy>()) {
  files_.planner.scene = pipeline_.scene().source;
}

Session::~Session() = default;

const planner::PriorInitializer& Session::prior() const {
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  if (!lazy_->prior) lazy_->prior = pipeline_.prior(files_.prior);
  return *lazy_->prior;
}

const critic::CriticSettings& Session::criticSettings() const {
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  if (!lazy_->critic_settings)
    lazy_->critic_settings =
        std::make_unique<critic::CriticSettings>(critic::loadCriticSettings(files_.critic_config));
  return *lazy_->critic_settings;
}

const critic::Critic& Session::critic() const {
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  if (!lazy_->critic) {
    if (files_.critic.empty())
      throw InputError(fmt::format(
          "the {} task has no critic model (its deployment accepts a plan with J <= tau_J)",
          enumName(pipeline_.scene().task)));
    auto model = std::make_unique<critic::Critic>(critic::Critic::load(files_.critic));
    const scene::TaskKind task = pipeline_.scene().task;
    if (model->heads() != critic::headNames(task))
      throw InputError(fmt::format(
          "{}: this critic judges the events {}; the {} task's are {} (a critic of another task? "
          "train one on this task's labels)",
          files_.critic, critic::headNamesText(model->heads()), enumName(task),
          critic::headNamesText(critic::headNames(task))));
    lazy_->critic = std::move(model);
  }
  return *lazy_->critic;
}

std::shared_ptr<const critic::EacGraspCost> Session::learnedCost() const {
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  if (!lazy_->cost) {
    const critic::CriticSettings& s = criticSettings();
    auto model = std::make_shared<const critic::Critic>(critic());
    critic::FeatureMap map(model->features(), pipeline_.layout(), pipeline_.robot(),
                           pipeline_.scene());
    lazy_->cost =
        std::make_shared<const critic::EacGraspCost>(model, s.score, s.cost, std::move(map));
  }
  return lazy_->cost;
}

const planner::Pipeline& Session::pipeline(critic::GraspCostKind cost) const {
  if (cost == critic::GraspCostKind::kPvo) return pipeline_;
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  if (!lazy_->learned)
    lazy_->learned = std::make_unique<planner::Pipeline>(pipeline_.withGraspCost(learnedCost()));
  return *lazy_->learned;
}

const DeployedPlanner& Session::deployed(critic::GraspCostKind cost) const {
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  std::unique_ptr<DeployedPlanner>& d = lazy_->deployed[static_cast<int>(cost)];
  if (!d)
    d = std::make_unique<DeployedPlanner>(
        pipeline(cost), prior(),
        files_.critic.empty() ? std::nullopt : std::optional<critic::Critic>(critic()),
        criticSettings().score, deploy_settings_);
  return *d;
}

const sim::Simulator& Session::simulator() const {
  std::lock_guard<std::recursive_mutex> lock(lazy_->mutex);
  if (!lazy_->simulator)
    lazy_->simulator =
        std::make_unique<sim::Simulator>(pipeline_.robot(), pipeline_.scene(), sim_settings_);
  return *lazy_->simulator;
}

std::unique_ptr<planner::Initializer> Session::initializer(const InitSpec& init) const {
  switch (init.kind) {
    case InitSpec::Kind::kHeuristic:
      return pipeline_.heuristic();
    case InitSpec::Kind::kPrior:
      if (init.path.empty()) return std::make_unique<planner::PriorInitializer>(prior());
      return pipeline_.prior(init.path);
    case InitSpec::Kind::kFile:
      return pipeline_.fromFile(init.path);
    case InitSpec::Kind::kGiven:
      return std::make_unique<planner::FixedInitializer>(init.z0, "given");
  }
  throw InternalError("Session::initializer: unknown kind");
}

planner::PlanResult Session::plan(const scene::Condition& condition, const InitSpec& init,
                                  critic::GraspCostKind cost, opt::Workspace* workspace,
                                  const planner::PlanOptions& options) const {
  const planner::Pipeline& p = pipeline(cost);
  const std::unique_ptr<planner::Initializer> owned =
      init.kind == InitSpec::Kind::kPrior && init.path.empty() ? nullptr : initializer(init);
  const planner::Initializer& chosen =
      owned ? *owned : static_cast<const planner::Initializer&>(prior());
  if (workspace != nullptr) return p.plan(condition, chosen, *workspace, nullptr, options);
  opt::Workspace local = p.makeWorkspace();
  return p.plan(condition, chosen, local, nullptr, options);
}

Deployment Session::deploy(const scene::Condition& condition, critic::GraspCostKind cost,
                           opt::Workspace* workspace, const DeployOptions& options) const {
  const DeployedPlanner& d = deployed(cost);
  Deployment out;
  if (workspace != nullptr) {
    out.result = d.plan(condition, *workspace, options);
  } else {
    opt::Workspace local = pipeline_.makeWorkspace();
    out.result = d.plan(condition, local, options);
  }
  out.plan = d.delivered(out.result);
  return out;
}

traj::SampledTrajectory Session::reference(const scene::Condition& condition, const VecX& z) const {
  return pipeline_.model().sampleTrajectory(condition, z, referenceRateHz());
}

sim::Outcome Session::fly(const scene::Condition& condition, const VecX& z, std::uint64_t seed,
                          const FlyOptions& options) const {
  const traj::SampledTrajectory ref = reference(condition, z);
  if (const std::string why = sim::referenceProblem(ref, sim_settings_); !why.empty()) {
    sim::Outcome o;
    o.task = pipeline_.scene().task;
    o.failure = sim::Failure::kNotFlown;
    o.detail = why;
    o.scene = sim::SceneSample::draw(sim_settings_, seed);
    return o;
  }
  return simulator().run(ref, condition.task, seed, options);
}

sim::Outcome Session::fly(const planner::PlanResult& plan, std::uint64_t seed,
                          const FlyOptions& options) const {
  if (!plan.planned())
    throw InputError("fly: the plan has no trajectory (" + plan.init.message + ")");
  return fly(plan.condition, plan.optimization.z, seed, options);
}

void Session::refuseOutputOverInput(const std::string& path, const std::string& what) const {
  refuseOverlappingFiles({{what, path}}, files_.named());
}

void Session::save(const std::string& path, const planner::PlanResult& plan,
                   critic::GraspCostKind cost, const nlohmann::ordered_json& extra) const {
  refuseOutputOverInput(path, "save");
  planner::writeTrajectoryFile(path, pipeline(cost), plan, referenceRateHz(), extra);
}

planner::TrajectoryFile Session::read(const std::string& path) const {
  return planner::readTrajectoryFile(path, pipeline_);
}

critic::CriticEvaluation Session::judge(const scene::Condition& condition, const VecX& z,
                                        VecX* features, bool gradient, MatX* jacobian) const {
  const critic::Critic& c = critic();
  const critic::FeatureMap map(c.features(), pipeline_.layout(), pipeline_.robot(),
                               pipeline_.scene());
  traj::MincoS3 minco;
  pipeline_.model().buildTrajectory(condition, z, &minco);
  return critic::judgeTrajectory(c, criticSettings().score, map, condition, z, &minco, gradient,
                                 features, jacobian);
}

}  // namespace talon::deploy
