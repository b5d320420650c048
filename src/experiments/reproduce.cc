#include "talon/experiments/reproduce.h"

#include <fmt/format.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/parse.h"
#include "talon/core/paths.h"
#include "talon/experiments/cross_task.h"

namespace talon::experiments {

namespace {
namespace fs = std::filesystem;

// The experiments the cross-task table is composed from, in evalCrossTask's order, and its
// figure (relative to OUT).
const char* const kCrossTask[] = {"gate", "throw", "throw-select"};
const std::string kCrossTaskFigure = "cross-task/cross_task.png";
}  // namespace

std::vector<Experiment> reproduceExperiments(Scale scale, const std::string& out, int jobs) {
  const int n = scale == Scale::kPaper ? 5000 : 2000;  // scenes per experiment (paper: 5,000)
  const std::string scenes = std::to_string(n);
  const std::vector<std::string> threads =
      jobs > 0 ? std::vector<std::string>{"--jobs", std::to_string(jobs)}
               : std::vector<std::string>{};
  auto with = [&](std::vector<std::string> a, bool threaded) {
    if (threaded) a.insert(a.end(), threads.begin(), threads.end());
    return a;
  };
  const std::string d = out + "/";
  return {
      {"landscape",
       "Local solutions under the progressive objectives (landscape figure)",
       with({"experiment", "landscape", "--out", d + "landscape"}, false),
       "landscape/landscape.md",
       "landscape/landscape.png",
       {}},
      {"q1",
       "Q1: planning and execution (Heuristic / Offline / Online)",
       with({"eval", "init", "--fly", "--conditions", scenes, "--seed", "900", "--out",
             d + "q1/eval_init.json"},
            true),
       "q1/eval_init.md",
       "q1/eval_init.png",
       {"prior-offline.safetensors", "prior-online.safetensors"}},
      {"q2",
       "Q2: candidate coverage and EAC selection (and the Q1 EAC column)",
       with({"eval", "select", "--conditions", scenes, "--seed", "900", "--out",
             d + "q2/eval_select.json"},
            true),
       "q2/eval_select.md",
       "q2/eval_select.png",
       {"prior-online.safetensors", "critic.safetensors"}},
      {"q3",
       "Q3: where execution feedback is introduced (GSD / RIR / EGJE / EAC)",
       with({"eval", "feedback", "--conditions", scenes, "--seed", "900", "--out",
             d + "q3/eval_feedback.json"},
            true),
       "q3/eval_feedback.md",
       "q3/eval_feedback.png",
       {"prior-online.safetensors", "prior-gsd.safetensors", "prior-rir.safetensors",
        "prior-egje.safetensors", "critic.safetensors"}},
      {"q4",
       "Q4: trajectory consistency (48 fresh conditions)",
       with({"eval", "consistency", "--development", scale == Scale::kPaper ? "500" : "200",
             "--evaluation", "48", "--out", d + "q4/eval_consistency.json"},
            true),
       "q4/eval_consistency.md",
       "q4/eval_consistency.png",
       {"prior-offline.safetensors", "prior-online.safetensors"}},
      {"q5",
       "Q5: EAC as the grasping cost (PVO vs EAC cost)",
       with({"eval", "grasp-cost", "--conditions", scenes, "--seed", "1100", "--out",
             d + "q5/eval_grasp_cost.json"},
            true),
       "q5/eval_grasp_cost.md",
       "q5/eval_grasp_cost.png",
       {"prior-online.safetensors", "critic.safetensors"}},
      {"waypoints",
       "Waypoint count (3 / 5 / 7 intermediate waypoints)",
       with({"experiment", "waypoints", "--out", d + "waypoints"}, false),
       "waypoints/waypoints.md",
       "waypoints/waypoints.png",
       {}},
      // The cross-task study (the paper's Discussion): the table is composed from these three
      // after they are done (kCrossTask).
      {"gate",
       "Cross-task: the Tilted Gate (Heuristic / Offline / Online, flown)",
       with({"eval", "init", "--task", "gate", "--fly", "--conditions", scenes, "--seed", "900",
             "--out", d + "gate/eval_init.json"},
            true),
       "gate/eval_init.md",
       "gate/eval_init.png",
       {"gate/prior-offline.safetensors", "gate/prior-online.safetensors"}},
      {"throw",
       "Cross-task: the Throw (Heuristic / Offline / Online, flown)",
       with({"eval", "init", "--task", "throw", "--fly", "--conditions", scenes, "--seed", "900",
             "--out", d + "throw/eval_init.json"},
            true),
       "throw/eval_init.md",
       "throw/eval_init.png",
       {"throw/prior-offline.safetensors", "throw/prior-online.safetensors"}},
      {"throw-select",
       "Cross-task: the Throw, Online against EAC deployed",
       with({"eval", "select", "--task", "throw", "--conditions", scenes, "--seed", "900", "--out",
             d + "throw-select/eval_select.json"},
            true),
       "throw-select/eval_select.md",
       "throw-select/eval_select.png",
       {"throw/prior-online.safetensors", "throw/critic.safetensors"}},
  };
}

namespace {

// The program that runs the experiments (this executable, which reproduce runs again for each):
// a rebuilt simulator or planner changes results that no model or settings file records.
const std::string& programHash() {
  static const std::string hash = [] {
    Checksum sum;
    sum.add(readFile("/proc/self/exe"));
    return sum.hex();
  }();
  return hash;
}

// What an experiment reads: the program, the shipped models it names and every settings file
// (config/, recursively). Retraining one model reruns only the experiments that use it; a
// rebuilt program reruns all of them.
std::string inputsHash(const Experiment& e) {
  std::vector<fs::path> files;
  for (const std::string& m : e.models)
    files.push_back(fs::path(dataRoot()) / "models" / m);
  for (const auto& f : fs::recursive_directory_iterator(fs::path(dataRoot()) / "config"))
    if (f.is_regular_file() && f.path().extension() == ".yaml") files.push_back(f.path());
  std::sort(files.begin(), files.end());
  Checksum sum;
  sum.add(programHash());
  for (const fs::path& f : files) {
    sum.add(fs::relative(f, dataRoot()).string());
    sum.add(fs::exists(f) ? readFile(f.string()) : std::string("(absent)"));
  }
  return sum.hex();
}

std::string joined(const std::vector<std::string>& argv) {
  std::string s = "talon";
  for (const std::string& a : argv)
    s += " " + shellQuoted(a);
  return s;
}

// The record of a finished experiment, if it is still valid: same command, same inputs, and
// its outputs present. Returns its wall time, or a negative number with the reason in @p why.
double finishedBefore(const std::string& out, const Experiment& e, std::string* why) {
  const std::string inputs = inputsHash(e);
  const fs::path done = fs::path(out) / e.name / "done.json";
  *why = "";
  if (!fs::exists(done)) return -1.0;
  try {
    const nlohmann::json j = nlohmann::json::parse(readFile(done.string()));
    if (j.at("command").get<std::string>() != joined(e.argv) ||
        j.at("inputs").get<std::string>() != inputs) {
      *why = "finished with another program, inputs or options, rerun";
      return -1.0;
    }
    for (const std::string& f : {e.report, e.figure})
      if (!fs::exists(fs::path(out) / f)) {
        *why = f + " is missing, rerun";
        return -1.0;
      }
    return j.at("wall_s").get<double>();
  } catch (const std::exception&) {
    *why = "unreadable done.json, rerun";
    return -1.0;
  }
}

// Runs this program with @p argv and waits; the child dies with this process (a killed
// reproduce leaves no orphan writing its outputs). Returns the exit code.
int runSelf(const std::vector<std::string>& argv, bool quiet) {
  std::vector<std::string> text = {"/proc/self/exe"};
  if (quiet) text.push_back("--quiet");
  text.insert(text.end(), argv.begin(), argv.end());
  std::vector<char*> args;
  for (std::string& a : text)
    args.push_back(a.data());
  args.push_back(nullptr);
  std::cout.flush();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw InputError("reproduce: cannot start a subcommand (fork failed)");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    // Under mpirun the experiments are spread over the ranks; each runs as a plain process.
    unsetenv("OMPI_COMM_WORLD_SIZE");
    unsetenv("PMI_SIZE");
    execv("/proc/self/exe", args.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw InputError("reproduce: a subcommand could not be waited for");
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string today() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&t));
  return buf;
}

// A report's own headings one level below the experiment's section ("# X" -> "#### X").
std::string demoted(const std::string& md) {
  std::string out;
  std::size_t a = 0;
  while (a < md.size()) {
    std::size_t b = md.find('\n', a);
    if (b == std::string::npos) b = md.size();
    const std::string line = md.substr(a, b - a);
    out += (line.rfind("#", 0) == 0 ? "###" + line : line) + "\n";
    a = b + 1;
  }
  return out;
}

// The cross-task table's section of the report.
struct CrossTaskSection {
  std::string markdown;   // "" when an experiment is not finished; the reason when not composed
  bool composed = false;  // its files (and figure) were written by this run
};

// Composes the cross-task table when its three experiments are among the finished @p ex:
// writes OUT/cross-task/cross_task.{json,md,png} and returns its section without the figure.
CrossTaskSection composeCrossTask(const ReproduceOptions& o, const std::vector<Experiment>& ex) {
  std::vector<std::string> json;
  for (const char* name : kCrossTask) {
    const auto it =
        std::find_if(ex.begin(), ex.end(), [&](const Experiment& e) { return e.name == name; });
    if (it == ex.end()) return {};
    json.push_back((fs::path(o.out) / it->report).replace_extension(".json").string());
  }
  const std::string out = (fs::path(o.out) / kCrossTaskFigure).replace_extension(".json").string();
  try {
    const Evaluation e = evalCrossTask({json[0], json[1], json[2]});
    writeEvaluation(evaluationFiles(out, {}), e);
    return {fmt::format("\n### Cross-task table (the paper's Discussion, from the gate, throw and "
                        "throw-select experiments)\n\n```sh\ntalon experiment cross-task --gate {} "
                        "--throw {} --select {} --out {}\n```\n\n{}",
                        json[0], json[1], json[2], out, demoted(e.markdown)),
            true};
  } catch (const std::exception& error) {
    return {fmt::format("\n### Cross-task table\n\n(not composed: {})\n", error.what()), false};
  }
}

// The Markdown of every finished experiment, figures linked relative to @p figures_prefix.
// @p cross_task is composeCrossTask's section, followed by its figure when it was composed.
std::string resultsMarkdown(const ReproduceOptions& o, const std::vector<Experiment>& ex,
                            const std::vector<double>& wall, const CrossTaskSection& cross_task,
                            const std::string& figures_prefix) {
  double total = 0.0;
  for (double w : wall)
    total += w;
  std::string md = fmt::format(
      "## `talon reproduce --scale {}` ({})\n\n"
      "Every table and figure below is written by the command named under it, from the shipped "
      "models; the wall time is that of the run that produced it on this machine "
      "(experiments: {:.1f} min in all).\n",
      enumName(o.scale), today(), total / 60.0);
  for (std::size_t i = 0; i < ex.size(); ++i) {
    const fs::path report = fs::path(o.out) / ex[i].report;
    md += fmt::format("\n### {}\n\n```sh\n{}\n```\n\nWall time {:.1f} min.\n\n", ex[i].title,
                      joined(ex[i].argv), wall[i] / 60.0);
    md += fs::exists(report) ? demoted(readFile(report.string())) : std::string("(no report)\n");
    md += fmt::format("\n![{}]({}{})\n", ex[i].name, figures_prefix,
                      figures_prefix.empty() ? ex[i].figure : ex[i].name + ".png");
  }
  md += cross_task.markdown;
  if (cross_task.composed && fs::exists(fs::path(o.out) / kCrossTaskFigure))
    md += fmt::format("\n![cross-task]({}{})\n", figures_prefix,
                      figures_prefix.empty() ? kCrossTaskFigure : std::string("cross-task.png"));
  return md;
}

constexpr const char* kBegin =
    "<!-- talon reproduce: begin (generated; edit the commands, not this) -->";
constexpr const char* kEnd = "<!-- talon reproduce: end -->";

void updateDoc(const ReproduceOptions& o, const std::vector<Experiment>& ex,
               const std::vector<double>& wall, const CrossTaskSection& cross_task) {
  const fs::path doc = o.update_doc;
  const fs::path figures =
      doc.parent_path() / "figures" / (std::string("reproduce-") + enumName(o.scale));
  fs::create_directories(figures);
  for (const Experiment& e : ex) {
    const fs::path png = fs::path(o.out) / e.figure;
    if (fs::exists(png))
      fs::copy_file(png, figures / (e.name + ".png"), fs::copy_options::overwrite_existing);
  }
  if (cross_task.composed && fs::exists(fs::path(o.out) / kCrossTaskFigure))
    fs::copy_file(fs::path(o.out) / kCrossTaskFigure, figures / "cross-task.png",
                  fs::copy_options::overwrite_existing);
  const std::string block =
      std::string(kBegin) + "\n" +
      resultsMarkdown(o, ex, wall, cross_task,
                      std::string("figures/reproduce-") + enumName(o.scale) + "/") +
      kEnd + "\n";
  std::string text = fs::exists(doc) ? readFile(doc.string()) : std::string("# Results\n\n");
  const std::size_t a = text.find(kBegin), b = text.find(kEnd);
  if (a != std::string::npos && b != std::string::npos && b > a) {
    text.replace(a, b + std::string(kEnd).size() + 1 - a, block);
  } else {
    // After the title line: the newest results first.
    const std::size_t nl = text.find('\n');
    text.insert(nl == std::string::npos ? text.size() : nl + 1, "\n" + block);
  }
  writeFileAtomic(doc.string(), text);
}

}  // namespace

ReproduceStatus runReproduce(const ReproduceOptions& o, const learn::Partition& partition,
                             const std::function<void(const std::string&)>& note) {
  const std::vector<Experiment> all = reproduceExperiments(o.scale, o.out, o.jobs);
  std::vector<Experiment> ex = all;
  if (!o.only.empty()) {
    if (splitList(o.only).empty()) throw InputError("--only: name at least one experiment");
    std::vector<Experiment> chosen;
    for (const std::string& name : splitList(o.only)) {
      const auto it =
          std::find_if(ex.begin(), ex.end(), [&](const Experiment& e) { return e.name == name; });
      if (it == ex.end()) {
        std::string names;
        for (const Experiment& e : ex)
          names += (names.empty() ? "" : ", ") + e.name;
        throw InputError(fmt::format("--only: no experiment '{}' ({})", name, names));
      }
      chosen.push_back(*it);
    }
    ex = chosen;
  }
  if (o.list) {
    for (const Experiment& e : ex)
      note(e.name + ": " + joined(e.argv));
    return {};
  }
  checkWritable(o.out + "/RESULTS.md", true);
  if (!o.update_doc.empty()) {
    if (fs::path(o.update_doc).extension() != ".md")
      throw InputError("--update-doc " + o.update_doc + ": name a Markdown (.md) file");
    checkWritable(o.update_doc, false);
  }
  std::vector<double> wall(ex.size(), 0.0);
  const auto start = std::chrono::steady_clock::now();
  // mpirun -np N: experiment i belongs to rank i % N; rank 0 reports when all are done.
  std::string failure;
  for (std::size_t i = 0; i < ex.size(); ++i) {
    if (static_cast<int>(i) % partition.size != partition.rank) continue;
    const Experiment& e = ex[i];
    const fs::path done = fs::path(o.out) / e.name / "done.json";
    const std::string command = joined(e.argv);
    std::string why;
    const double before = finishedBefore(o.out, e, &why);
    if (before >= 0.0) {
      wall[i] = before;
      note(fmt::format("[{}/{}] {}: done before ({:.1f} min), skipped", i + 1, ex.size(), e.name,
                       wall[i] / 60.0));
      continue;
    }
    if (!why.empty()) note(fmt::format("[{}/{}] {}: {}", i + 1, ex.size(), e.name, why));
    fs::remove(done);
    note(fmt::format("[{}/{}] {}: {}", i + 1, ex.size(), e.name, command));
    fs::create_directories(done.parent_path());
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = runSelf(e.argv, o.quiet);
    wall[i] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (rc != 0 && partition.size > 1) {
      failure = fmt::format("reproduce: {} failed (exit {}) on rank {}; rerun to resume from it",
                            e.name, rc, partition.rank);
      break;
    }
    if (rc == 1)
      return {1, fmt::format(
                     "reproduce: {} did its work but its result did not pass (exit 1); rerun to "
                     "resume",
                     e.name)};
    if (rc == 2) return {2, fmt::format("reproduce: {} refused its input (exit 2)", e.name)};
    if (rc != 0)
      return {rc, fmt::format("reproduce: {} failed (exit {}{}); rerun to resume from it", e.name,
                              rc, rc > 128 ? fmt::format(", signal {}", rc - 128) : std::string())};
    writeFileAtomic(
        done.string(),
        nlohmann::ordered_json{
            {"command", command}, {"inputs", inputsHash(e)}, {"wall_s", wall[i]}, {"date", today()}}
                .dump(1) +
            "\n");
  }
  if (partition.size > 1) {
    std::vector<double> failed = {failure.empty() ? 0.0 : 1.0};
    partition.share(&failed);  // also the barrier: every rank's experiments are done
    if (!failure.empty()) return {3, failure};
    if (failed[0] > 0.0) return {3, "reproduce: an experiment failed on another rank"};
    if (partition.rank != 0) return {};
  }
  // The results of every experiment finished in OUT (this run's and earlier ones'), in order:
  // a run with --only does not drop the others from the report.
  std::vector<Experiment> finished;
  std::vector<double> finished_wall;
  for (const Experiment& e : all) {
    std::string why;
    const double w = finishedBefore(o.out, e, &why);
    if (w >= 0.0) {
      finished.push_back(e);
      finished_wall.push_back(w);
    }
  }
  const CrossTaskSection cross_task = composeCrossTask(o, finished);
  writeFileAtomic(o.out + "/RESULTS.md",
                  resultsMarkdown(o, finished, finished_wall, cross_task, ""));
  if (!o.update_doc.empty()) updateDoc(o, finished, finished_wall, cross_task);
  note(fmt::format(
      "all {} experiments done ({:.1f} min this run) -> {}/RESULTS.md{}", ex.size(),
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 60.0, o.out,
      o.update_doc.empty() ? "" : ", " + o.update_doc));
  return {};
}
}  // namespace talon::experiments
