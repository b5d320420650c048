#include "talon/sim/settings.h"

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/paths.h"

namespace talon::sim {

TALON_DEFINE_SCHEMA(ControllerGains, TALON_GAIN_FIELDS)
namespace {
void checkSim(const FieldCheck& c, const SimSettings& s) {
  c.require(s.object_mass_max_kg >= s.object_mass_min_kg, "object_mass_max_kg",
            "must be >= object_mass_min_kg");
  c.require(s.friction_max >= s.friction_min, "friction_max", "must be >= friction_min");
  c.require(s.object_width_max_m >= s.object_width_min_m, "object_width_max_m",
            "must be >= object_width_min_m");
}
}  // namespace
TALON_DEFINE_SCHEMA_WITH_RELATIONS(SimSettings, TALON_SIM_FIELDS, checkSim)

void SimSettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

SimSettings loadSimSettings(const std::string& path) {
  return SimSettings::schema().load(path);
}

std::string defaultSimPath() {
  return dataPath("config/sim.yaml");
}

}  // namespace talon::sim
