#include "cli_util.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "talon/core/error.h"
#include "talon/core/file_io.h"

namespace talon::cli {

std::vector<double> parseNumbers(const std::string& text, int count, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string field =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const char* begin = field.c_str();
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(begin, &end);
    while (end != nullptr && (*end == ' ' || *end == '\t'))
      ++end;
    if (field.find_first_not_of(" \t") == std::string::npos || end == begin || *end != '\0' ||
        errno == ERANGE)
      throw InputError(fmt::format("{}: '{}' is not a number (expected {} comma-separated numbers)",
                                   what, field, count));
    if (!std::isfinite(value))
      throw InputError(fmt::format("{}: '{}' is not a finite number", what, field));
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(values.size()) != count)
    throw InputError(fmt::format("{}: expected {} comma-separated numbers, got {} ('{}')", what,
                                 count, values.size(), text));
  return values;
}

Vec3 parseVec3(const std::string& text, const std::string& what) {
  const std::vector<double> v = parseNumbers(text, 3, what);
  return Vec3(v[0], v[1], v[2]);
}

nlohmann::ordered_json toJson(const VecX& v) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    out.push_back(v[i]);
  return out;
}

scene::Condition parseCondition(const std::string& text, const std::string& what) {
  const std::vector<double> c = parseNumbers(text, 6, what);
  return scene::Condition::fromVector(Eigen::Map<const Vec6>(c.data()));
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::size_t a = 0;
  while (a <= text.size()) {
    const std::size_t b = std::min(text.find(',', a), text.size());
    if (b > a) items.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  return items;
}

void printJson(const nlohmann::ordered_json& value) {
  std::cout << value.dump() << std::endl;
}

void addPlannerOptions(CLI::App* app, planner::PlannerFiles* files) {
  app->add_option("--scene", files->scene, "Scene file (YAML)")->capture_default_str();
  app->add_option("--robot", files->robot, "Robot file (YAML)")->capture_default_str();
  app->add_option("--optimizer", files->optimizer, "Optimizer settings and calibration (YAML)")
      ->capture_default_str();
  app->add_option("--heuristic", files->heuristic, "Heuristic initializer settings (YAML)")
      ->capture_default_str();
}

void writeOutput(const std::string& path, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir);
  writeFileAtomic(path, text);
}

void runPlotter(const std::string& script, const std::vector<std::string>& args) {
  std::string command = fmt::format("/usr/bin/python3 '{}/tools/{}'", TALON_SOURCE_DIR, script);
  for (const std::string& a : args)
    command += " '" + a + "'";
  if (std::system(command.c_str()) != 0)
    throw InputError("the plotter " + script +
                     " failed (needs /usr/bin/python3 with matplotlib: scripts/install-deps.sh)");
}

void Progress::operator()(int done, int total) {
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < std::chrono::milliseconds(200)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::cerr << fmt::format("\r{}: {}/{}, ETA {:.0f} s   ", label_, done, total,
                           done > 0 ? elapsed / done * (total - done) : 0.0)
            << std::flush;
  printed_ = true;
}

Progress::~Progress() {
  if (printed_) std::cerr << "\n";
}

}  // namespace talon::cli
