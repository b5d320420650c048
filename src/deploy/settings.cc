#include "talon/deploy/settings.h"

#include "talon/core/paths.h"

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

}  // namespace talon::deploy
