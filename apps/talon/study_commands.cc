// The studies: `talon eval` (Q1-Q5), `talon experiment` (landscape, execution, waypoints,
// cross-task),
// `talon bench` and `talon reproduce`. Each is a library call (experiments/evaluation.h,
// bench.h, reproduce.h); a command parses its options and writes the result.
#include <algorithm>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/paths.h"
#include "talon/experiments/bench.h"
#include "talon/experiments/cross_task.h"
#include "talon/experiments/execution.h"
#include "talon/experiments/reproduce.h"
#include "talon/train/mpi.h"

namespace talon::cli {

namespace {

// The options every study shares and those of some.
struct StudyOptions {
  deploy::SessionFiles files;
  experiments::EvalRequest request;
  std::string out;
  int jobs = 0;
  std::string methods = "heuristic,offline,online";
  std::string offline = learn::defaultOfflinePriorPath();
  bool fly = false;
  experiments::FeedbackPriors priors{dataPath("models/prior-gsd.safetensors"),
                                     dataPath("models/prior-rir.safetensors"),
                                     dataPath("models/prior-egje.safetensors")};
  experiments::ConsistencyOptions consistency;
  experiments::LandscapeSettings landscape;
  std::string condition = "-1.5,0.0,0.5,1.5,0.0,0.5";
  std::string init = "heuristic";
  std::string counts = "3,5,7";
  std::string caps;  // empty: experiments::defaultBudgetCaps()
};
using Study = std::function<experiments::Evaluation(const deploy::Session&, const StudyOptions&,
                                                    const experiments::EvalRequest&)>;

// A study command writing --out (a .json, with its .md and .png); @p in_folder: --out is a
// folder and the files are OUT/NAME.*; @p command: the JSON records the command line.
CLI::App* addStudy(CLI::App* parent, const std::string& name, const std::string& doc,
                   std::shared_ptr<StudyOptions> o, unsigned files, bool in_folder, bool command,
                   const Study& study) {
  CLI::App* c = parent->add_subcommand(name, doc);
  addSessionOptions(c, &o->files, files, &o->offline);
  c->add_option("--out", o->out,
                in_folder ? "Output directory" : "Output JSON (a .md table and a .png beside it)");
  c->callback([o, name, in_folder, command, study] {
    const std::string out = in_folder ? o->out + "/" + name + ".json" : o->out;
    std::vector<NamedPath> inputs = o->files.named();
    inputs.insert(inputs.end(), {{"--offline", o->offline},
                                 {"--gsd", o->priors.gsd},
                                 {"--rir", o->priors.rir},
                                 {"--egje", o->priors.egje}});
    const experiments::EvaluationFiles files = experiments::evaluationFiles(out, inputs);
    const deploy::Session session(o->files);
    experiments::Evaluation e = study(session, *o, withRun(o->request, o->jobs, name + ":"));
    if (command) e.json["command"] = invocation();
    experiments::writeEvaluation(files, e);
    std::cout << e.markdown << "wrote " << files.json << ", " << files.markdown
              << (e.plotter.empty() ? "" : ", " + files.figure) << "\n";
  });
  return c;
}

std::shared_ptr<StudyOptions> study(int conditions, std::uint64_t seed, const std::string& out) {
  auto o = std::make_shared<StudyOptions>();
  o->request = experiments::EvalRequest(conditions, seed);
  o->out = out;
  return o;
}

void registerEval(CLI::App& app) {
  CLI::App* eval = app.add_subcommand("eval", "Evaluations");
  eval->require_subcommand(1);
  auto i = study(1000, 900, "out/eval_init.json");
  CLI::App* ei =
      addStudy(eval, "init", "Compare initializers on the same fresh conditions", i,
               kPlannerFiles | kPriorFile | kSimFile, false, false,
               [](const deploy::Session& s, const StudyOptions& o, const auto& r) {
                 return experiments::evalInit(s, r, splitList(o.methods), o.offline, o.fly);
               });
  addRequestOptions(ei, &i->request, &i->jobs, "Condition seed (disjoint from training)");
  ei->add_option("--methods", i->methods, "Comma-separated: heuristic, offline, online");
  ei->add_option("--offline", i->offline, "Offline prior");
  ei->add_flag("--fly", i->fly, "Also fly every plan in the simulator (contact, lift, complete)");

  const struct {
    const char* name;
    std::uint64_t seed;
    const char* out;
    const char* seed_doc;
    const char* doc;
    Study run;
  } flown[] = {
      {"select", 900, "out/q2/eval_select.json", "Condition seed (disjoint from the labels')",
       "Q2: Online mean, Cost-first K4, EAC fixed K4, EAC deployed and Oracle K4 on the same "
       "flown candidates; the Q1 EAC column",
       [](const deploy::Session& s, const StudyOptions&, const auto& r) {
         return experiments::evalSelect(s, r);
       }},
      {"grasp-cost", 1100, "out/q5/eval_grasp_cost.json",
       "Condition seed (disjoint from the labels' and Q1/Q2's)",
       "Q5: the prescribed PVO grasping cost vs the frozen critic's energy as the cost, from the "
       "same Online initializations, flown; recoveries, harms and feature contributions",
       [](const deploy::Session& s, const StudyOptions&, const auto& r) {
         return experiments::evalGraspCost(s, r);
       }},
      {"feedback", 900, "out/q3/eval_feedback.json",
       "Condition seed (Q1 and Q2 use 900: the same scenes)",
       "Q3: execution feedback in the prior (GSD, RIR, EGJE; one call each) vs after "
       "optimization (EAC deployed), paired against Online on the same flown scenes",
       [](const deploy::Session& s, const StudyOptions& o, const auto& r) {
         return experiments::evalFeedback(s, r, o.priors);
       }}};
  for (const auto& f : flown) {
    auto o = study(2000, f.seed, f.out);
    CLI::App* c = addStudy(eval, f.name, f.doc, o, kAllFiles, false, true, f.run);
    addRequestOptions(c, &o->request, &o->jobs, f.seed_doc);
    if (std::string(f.name) != "feedback") continue;
    c->add_option("--gsd", o->priors.gsd, "GSD prior (talon evolve --gate execution)");
    c->add_option("--rir", o->priors.rir,
                  "RIR prior (talon evolve --gate execution --recovery-only)");
    c->add_option("--egje", o->priors.egje,
                  "EGJE prior (talon evolve --gate execution from Offline)");
  }

  auto q = study(0, 0, "out/q4/eval_consistency.json");
  experiments::ConsistencyOptions& s = q->consistency;
  CLI::App* ec = addStudy(
      eval, "consistency",
      "Q4: sensitivity to initialization perturbations, spread under nearby conditions, and the "
      "constant vs quadratic model of the aligned end-effector paths (no simulator)",
      q, kPlannerFiles | kPriorFile, false, true,
      [](const deploy::Session& session, const StudyOptions& o, const auto& r) {
        experiments::ConsistencyOptions c = o.consistency;
        c.threads = r.threads;
        return experiments::evalConsistency(session, splitList(o.methods), o.offline, c,
                                            r.progress);
      });
  ec->add_option("--methods", q->methods, "Comma-separated: heuristic, offline, online");
  ec->add_option("--offline", q->offline, "Offline prior");
  ec->add_option("--sensitivity-conditions", s.sensitivity_conditions,
                 "Conditions of the perturbation study (averaged)")
      ->check(CLI::Range(1, 100000));
  ec->add_option("--nearby", s.nearby_samples, "Conditions near the base one")
      ->check(CLI::Range(2, 100000));
  ec->add_option("--development", s.development,
                 "Conditions the constant and quadratic models are fitted on")
      ->check(CLI::Range(30, 1000000));
  ec->add_option("--evaluation", s.evaluation, "Fresh conditions they are evaluated on")
      ->check(CLI::Range(1, 1000000));
  ec->add_option("--seed", s.seed, "Condition seed (evaluation: seed + 1)");
  ec->add_option("--jobs", q->jobs, "Threads (default: all cores)");

  auto b = study(300, 900, "out/eval_budget.json");
  CLI::App* eb = addStudy(
      eval, "budget",
      "Pass rate and median J of each initializer against the optimizer's iteration cap tau_iter",
      b, kPlannerFiles | kPriorFile, false, true,
      [](const deploy::Session& s, const StudyOptions& o, const auto& r) {
        return experiments::evalBudget(
            s, r,
            o.caps.empty() ? std::vector<int>{} : parseIntegerList(o.caps, "--caps", 1, 100000),
            splitList(o.methods), o.offline);
      });
  addRequestOptions(eb, &b->request, &b->jobs);
  eb->add_option("--caps", b->caps, "Comma-separated iteration caps (default 5,...,400)");
  eb->add_option("--methods", b->methods, "Comma-separated: heuristic, offline, online");
  eb->add_option("--offline", b->offline, "Offline prior");
}

void registerCrossTask(CLI::App* exp) {
  auto files = std::make_shared<experiments::CrossTaskFiles>();
  auto out = std::make_shared<std::string>("out/cross_task.json");
  CLI::App* c = exp->add_subcommand(
      "cross-task",
      "The paper's cross-task table from the records of eval init --task gate --fly, eval init "
      "--task throw --fly and eval select --task throw");
  c->add_option("--gate", files->gate_init, "eval init --task gate record (JSON)")->required();
  c->add_option("--throw", files->throw_init, "eval init --task throw --fly record (JSON)")
      ->required();
  c->add_option("--select", files->throw_select, "eval select --task throw record (JSON)")
      ->required();
  c->add_option("--out", *out, "Output: OUT.json, and OUT.md and OUT.png beside it");
  c->callback([files, out] {
    const experiments::EvaluationFiles written =
        experiments::evaluationFiles(*out, {{"--gate", files->gate_init},
                                            {"--throw", files->throw_init},
                                            {"--select", files->throw_select}});
    experiments::Evaluation e = experiments::evalCrossTask(*files);
    e.json["command"] = invocation();
    experiments::writeEvaluation(written, e);
    std::cout << e.markdown << "wrote " << written.json << ", " << written.markdown << ", "
              << written.figure << "\n";
  });
}

void registerExperiments(CLI::App& app) {
  CLI::App* exp = app.add_subcommand("experiment", "The paper's experiments");
  exp->require_subcommand(1);
  auto l = study(0, 0, "out/landscape");
  CLI::App* land =
      addStudy(exp, "landscape", "Local solutions under J^(0)..J^(3) from random initializations",
               l, kPlannerFiles, true, false,
               [](const deploy::Session& s, const StudyOptions& o, const auto& r) {
                 return experiments::evalLandscape(s, parseCondition(o.condition, "--condition"),
                                                   o.landscape, r.progress);
               });
  land->add_option("--inits", l->landscape.initializations, "Random initializations per objective");
  land->add_option("--seed", l->landscape.seed, "Seed of the initializations");
  land->add_option("--condition", l->condition, "Condition (local frame), 6 numbers");
  land->add_option("--cluster-radius", l->landscape.cluster_radius_m,
                   "Merge radius of local solutions [m]");

  auto e = study(200, 7, "out/execution");
  CLI::App* ex = addStudy(
      exp, "execution", "Plan and fly sampled conditions: success rate and failure reasons", e,
      kPlannerFiles | kPriorFile | kSimFile, true, false,
      [](const deploy::Session& s, const StudyOptions& o, const auto& r) {
        return experiments::evalExecution(s, r, deploy::InitSpec::parse(o.init));
      });
  addRequestOptions(ex, &e->request, &e->jobs);
  ex->add_option("--init", e->init, "Initializer: heuristic, prior or a trajectory file");

  auto w = study(3, 1400, "out/waypoints");
  CLI::App* wp = addStudy(exp, "waypoints",
                          "Waypoint count: 3 / 5 / 7 intermediate waypoints on the same boundary "
                          "configurations (faded where J exceeds tau_J)",
                          w, kPlannerFiles, true, true,
                          [](const deploy::Session& s, const StudyOptions& o, const auto& r) {
                            return experiments::evalWaypoints(
                                s, r, parseIntegerList(o.counts, "--counts", 1, 31));
                          });
  wp->add_option("--seed", w->request.seed, "Seed of the boundary configurations");
  wp->add_option("--conditions", w->request.conditions, "Number of boundary configurations")
      ->check(CLI::Range(1, 100));
  wp->add_option("--counts", w->counts, "Comma-separated odd counts of intermediate waypoints")
      ->check(inputCheck([](const std::string& t) { parseIntegerList(t, "--counts", 1, 31); },
                         "odd counts"));  // refused before the folder is made
  registerCrossTask(exp);
}

void registerBench(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks of the planner");
  bench->require_subcommand(1);
  auto p = study(100, 1, "");
  CLI::App* plan =
      bench->add_subcommand("plan", "Plan N sampled conditions; timing, pass and usable rates");
  addSessionOptions(plan, &p->files, kPlannerFiles | kPriorFile);
  plan->add_option("--conditions", p->request.conditions, "Number of conditions");
  plan->add_option("--seed", p->request.seed, "Condition seed");
  plan->add_option("--init", p->init, "Initializer: heuristic, prior or a trajectory file");
  plan->add_option("--json", p->out, "Also write the summary and every run to this file");
  plan->callback([p] {
    checkOutputs({p->out}, true);
    const deploy::Session session(p->files);
    nlohmann::ordered_json out =
        experiments::benchPlanJson(session, deploy::InitSpec::parse(p->init), p->request.conditions,
                                   p->request.seed, !p->out.empty(), Progress("bench plan"));
    if (!p->out.empty()) writeOutput(p->out, out.dump(1) + "\n");
    out.erase("runs");
    std::cout << out.dump(2) << std::endl;
  });

  auto s = study(40, 7, "");
  CLI::App* simb =
      bench->add_subcommand("sim", "Rollout throughput of the simulator on planned trajectories");
  addSessionOptions(simb, &s->files, kPlannerFiles | kSimFile);
  simb->add_option("--rollouts", s->request.conditions, "Number of rollouts")
      ->check(CLI::Range(1, 100000));
  simb->add_option("--jobs", s->jobs, "Threads (default: all cores)");
  simb->add_option("--seed", s->request.seed, "Condition seed");
  simb->callback([s] {
    const deploy::Session session(s->files);
    std::cout << experiments::rolloutThroughputJson(session, s->request.conditions, s->request.seed,
                                                    threadCount(s->jobs))
                     .dump(2)
              << std::endl;
  });

  auto d = study(500, 7, "");
  CLI::App* dep = bench->add_subcommand(
      "deploy", "The deployed planner on one thread: planning time per stage, calls, acceptance");
  addSessionOptions(dep, &d->files, kPlannerFiles | kPriorFile | kCriticFiles | kDeployFile);
  dep->add_option("--conditions", d->request.conditions, "Number of conditions");
  dep->add_option("--seed", d->request.seed, "Condition seed");
  dep->callback([d] {
    const deploy::Session session(d->files);
    std::cout << experiments::benchDeployJson(session, d->request.conditions, d->request.seed,
                                              Progress("bench deploy: plans"))
                     .dump(2)
              << std::endl;
  });
}

void registerReproduce(CLI::App& app) {
  auto o = std::make_shared<experiments::ReproduceOptions>();
  CLI::App* r = app.add_subcommand(
      "reproduce",
      "Every experiment of the paper (landscape, Q1-Q5, waypoint count, the cross-task study) from "
      "the shipped models; "
      "resumable (finished experiments are skipped)");
  addChoice(r, "--scale", &o->scale, "2,000 scenes per experiment or the paper's 5,000");
  r->add_option("--out", o->out, "Output directory (default: out/reproduce-SCALE)");
  r->add_option("--jobs", o->jobs, "Threads per experiment (default: all cores)");
  r->add_option("--update-doc", o->update_doc,
                "Also replace the generated block of this Markdown file (docs/RESULTS.md) and "
                "copy the figures beside it");
  r->add_flag("--list", o->list, "Only print the commands");
  r->add_option("--only", o->only, "Comma-separated experiments to run (default: all; see --list)");
  r->callback([o, r] {
    experiments::ReproduceOptions opts = *o;
    if (r->count("--out") == 0) opts.out = std::string("out/reproduce-") + enumName(opts.scale);
    opts.quiet = quietInvocation();
    const experiments::ReproduceStatus s =
        experiments::runReproduce(opts, train::processPartition(),
                                  [](const std::string& line) { std::cout << line << std::endl; });
    if (s.exit_code == 1) throw NotPassed(s.message);
    if (s.exit_code == 2) throw InputError(s.message);
    if (s.exit_code != 0) throw std::runtime_error(s.message);
  });
}

}  // namespace

void registerStudyCommands(CLI::App& app) {
  registerEval(app);
  registerExperiments(app);
  registerBench(app);
  registerReproduce(app);
}

}  // namespace talon::cli
