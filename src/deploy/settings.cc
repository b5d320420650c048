#include "talon/deploy/settings.h"

#include <functional>
#include <map>

#include "talon/core/error.h"
#include "talon/core/paths.h"
#include "talon/critic/settings.h"
#include "talon/init/heuristic.h"
#include "talon/learn/evolution_settings.h"
#include "talon/opt/settings.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/settings.h"

namespace talon::deploy {

TALON_DEFINE_SCHEMA(DeploySettings, TALON_DEPLOY_FIELDS)

void DeploySettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

DeploySettings loadDeploySettings(const std::string& path) {
  return DeploySettings::schema().load(path);
}

std::string defaultDeployPath() {
  return dataPath("config/deploy.yaml");
}

namespace {
// A settings kind: the table of a file and the shipped file's path.
struct Kind {
  std::function<std::string(const std::string&)> table;
  std::string (*path)();
};

template <class S>
Kind kind(std::string (*path)()) {
  return {[](const std::string& file) {
            return "# " + file + "\n" + fieldTable(S::schema().rows(S::schema().load(file)));
          },
          path};
}
}  // namespace

std::string settingsTable(const std::string& which, const std::string& file) {
  static const std::map<std::string, Kind> kinds = {
      {"robot", kind<robot::RobotParams>(robot::defaultRobotPath)},
      {"optimizer", kind<opt::OptimizerSettings>(opt::defaultOptimizerPath)},
      {"heuristic", kind<init::HeuristicSettings>(init::defaultHeuristicPath)},
      {"sim", kind<sim::SimSettings>(sim::defaultSimPath)},
      {"evolution", kind<learn::EvolutionSettings>(learn::defaultEvolutionPath)},
      {"critic", kind<critic::CriticSettings>(critic::defaultCriticPath)},
      {"deploy", kind<DeploySettings>(defaultDeployPath)}};
  const auto it = kinds.find(which);
  if (it == kinds.end())
    throw InputError("config show: unknown settings '" + which +
                     "' (robot, optimizer, heuristic, sim, evolution, critic, deploy)");
  return it->second.table(file.empty() ? it->second.path() : file);
}

}  // namespace talon::deploy
