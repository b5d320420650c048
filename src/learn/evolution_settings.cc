#include "talon/learn/evolution_settings.h"

#include <algorithm>
#include <cmath>

#include "talon/core/paths.h"

namespace talon::learn {

namespace {
double schedule(const std::vector<double>& values, int t, int rounds) {
  if (values.size() == 1 || rounds <= 1) return values.front();
  const double s =
      std::clamp(static_cast<double>(t) / (rounds - 1), 0.0, 1.0) * (values.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(s), values.size() - 2);
  return values[i] + (s - i) * (values[i + 1] - values[i]);
}
}  // namespace

int EvolutionSettings::candidatesAt(int t) const {
  std::vector<double> k(candidates.begin(), candidates.end());
  return std::max(1, static_cast<int>(std::lround(schedule(k, t, schedule_rounds))));
}

double EvolutionSettings::sigmaAt(int t) const {
  return schedule(sigma, t, schedule_rounds);
}

TALON_DEFINE_SCHEMA(EvolutionSettings, TALON_EVOLUTION_FIELDS)

void EvolutionSettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

EvolutionSettings loadEvolutionSettings(const std::string& path) {
  return EvolutionSettings::schema().load(path);
}

std::string defaultEvolutionPath() {
  return dataPath("config/evolution.yaml");
}

}  // namespace talon::learn
