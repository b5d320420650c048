#include "talon/opt/settings.h"

#include <fmt/format.h>

#include <cmath>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/paths.h"

namespace talon::opt {

TALON_DEFINE_SCHEMA(PenaltyWeights, TALON_PENALTY_WEIGHT_FIELDS)
TALON_DEFINE_SCHEMA(LbfgsSettings, TALON_LBFGS_FIELDS)
TALON_DEFINE_SCHEMA(GateTermSettings, TALON_GATE_TERM_FIELDS)
TALON_DEFINE_SCHEMA(ThrowTermSettings, TALON_THROW_TERM_FIELDS)
namespace {
constexpr double kMaxTauJ = 1e6;

void checkCalibration(const FieldCheck& c, const Calibration& s) {
  c.require(std::isfinite(s.tau_J), "tau_J",
            "missing or not finite: calibrate the pass test (talon calibrate --write)");
  c.positive("tau_J", s.tau_J);
  // J of a usable plan is a few hundred; a threshold beyond 1e6 passes everything.
  c.require(s.tau_J <= kMaxTauJ, "tau_J",
            fmt::format("must be <= {:g} (a larger threshold passes every plan)", kMaxTauJ));
}
void checkOptimizer(const FieldCheck& c, const OptimizerSettings& s) {
  c.require(s.grasp_waypoint <= s.pieces - 1, "grasp_waypoint", "must be in [1, pieces - 1]");
}
}  // namespace
TALON_DEFINE_SCHEMA_WITH_RELATIONS(Calibration, TALON_CALIBRATION_FIELDS, checkCalibration)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(OptimizerSettings, TALON_OPTIMIZER_FIELDS, checkOptimizer)

void OptimizerSettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

OptimizerSettings loadOptimizerSettings(const std::string& path) {
  return OptimizerSettings::schema().load(path);
}

std::string defaultOptimizerPath() {
  return dataPath("config/optimizer.yaml");
}

}  // namespace talon::opt
