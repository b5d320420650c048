#include "cli_util.h"

#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/paths.h"

extern char** environ;

namespace talon::cli {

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
  app->add_option("--scene", files->scene, "Scene file (YAML)");
  app->add_option("--robot", files->robot, "Robot file (YAML)");
  app->add_option("--optimizer", files->optimizer, "Optimizer settings and calibration (YAML)");
  app->add_option("--heuristic", files->heuristic, "Heuristic initializer settings (YAML)");
}

void writeOutput(const std::string& path, const std::string& text) {
  checkWritable(path, true);
  writeFileAtomic(path, text);
}

void runPlotter(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv_text = {"/usr/bin/python3", dataPath("tools/" + script)};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0)
    throw InputError("cannot start /usr/bin/python3 for the plotter " + script +
                     " (scripts/install-deps.sh installs it)");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError("the plotter " + script + " could not be waited for");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError("the plotter " + script +
                     " failed (needs /usr/bin/python3 with matplotlib: scripts/install-deps.sh)");
}

namespace {
std::string& invocationText() {
  static std::string text = "talon";
  return text;
}
bool& quietFlag() {
  static bool quiet = false;
  return quiet;
}
}  // namespace

std::string shellQuoted(const std::string& a) {
  if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789-_./,=:+@%") == std::string::npos)
    return a;
  std::string q = "'";
  for (char c : a)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

void setInvocation(int argc, char** argv) {
  std::string text = "talon";
  for (int i = 1; i < argc; ++i) {
    text += " " + shellQuoted(argv[i]);
    if (std::string(argv[i]) == "--quiet") quietFlag() = true;
  }
  invocationText() = text;
}

const std::string& invocation() {
  return invocationText();
}

bool quietInvocation() {
  return quietFlag();
}

void refuseOverwritingInputs(const std::string& out, const std::vector<std::string>& inputs) {
  std::error_code ec;
  const std::filesystem::path o = std::filesystem::weakly_canonical(out, ec);
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    std::error_code ec2;
    if (!ec && std::filesystem::weakly_canonical(in, ec2) == o && !ec2)
      throw InputError("--out " + out + " is an input of this command (" + in + ")");
    std::error_code ec3;  // the same file under another name (a hard link)
    if (std::filesystem::exists(out, ec3) && std::filesystem::equivalent(out, in, ec3) && !ec3)
      throw InputError("--out " + out + " is an input of this command (" + in + ", the same file)");
  }
}

std::string jsonOutputStem(const std::string& out, const std::vector<std::string>& inputs) {
  const std::string name = std::filesystem::path(out).filename().string();
  if (name.size() <= 5 || name.substr(name.size() - 5) != ".json")
    throw InputError("--out " + out +
                     ": name a .json file (the .md table and the .png figure are written beside "
                     "it under the same name)");
  refuseOverwritingInputs(out, inputs);
  return out.substr(0, out.size() - 5);
}

void writeEvaluation(const std::string& out, const nlohmann::ordered_json& j, const std::string& md,
                     const std::string& plotter) {
  const std::string stem = jsonOutputStem(out);
  writeOutput(out, j.dump(1) + "\n");
  writeOutput(stem + ".md", md);
  std::cout << md;
  runPlotter(plotter, {out, stem + ".png"});
  std::cout << "wrote " << out << ", " << stem << ".md, " << stem << ".png\n";
}

void checkOutputs(const std::vector<std::string>& paths, bool create_directories) {
  for (const std::string& p : paths)
    if (!p.empty()) checkWritable(p, create_directories);
}

}  // namespace talon::cli
