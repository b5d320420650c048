#include "talon/critic/settings.h"

#include "talon/core/config.h"
#include "talon/core/paths.h"

namespace talon::critic {

TALON_DEFINE_SCHEMA(FeatureSettings, TALON_CRITIC_FEATURE_FIELDS)
TALON_DEFINE_SCHEMA(ScoreSettings, TALON_CRITIC_SCORE_FIELDS)
TALON_DEFINE_SCHEMA(CostSettings, TALON_CRITIC_COST_FIELDS)
TALON_DEFINE_SCHEMA(LabelSettings, TALON_CRITIC_LABEL_FIELDS)
namespace {
void checkTrain(const FieldCheck& c, const TrainSettings& s) {
  c.require(s.validation_fraction + s.calibration_fraction + s.test_fraction <= 0.9,
            "test_fraction",
            "validation + calibration + test fractions must leave >= 10 % to train");
  c.require(!s.hidden.empty(), "hidden", "needs at least one hidden layer");
}
}  // namespace
TALON_DEFINE_SCHEMA_WITH_RELATIONS(TrainSettings, TALON_CRITIC_TRAIN_FIELDS, checkTrain)
TALON_DEFINE_SCHEMA(CriticSettings, TALON_CRITIC_FIELDS)

void CriticSettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

CriticSettings loadCriticSettings(const std::string& path) {
  return CriticSettings::schema().load(path);
}

std::string defaultCriticPath() {
  return dataPath("config/critic.yaml");
}

}  // namespace talon::critic
