/// @file
/// The Python module `talon` (pybind11, numpy in and out). It is a thin caller of the library's
/// session (deploy::Session): planning is Session::plan and Session::deploy, the file is
/// Session::save, a rollout is Session::fly, a verdict critic::judgeTrajectory.
/// The GIL is released while C++ plans, simulates or predicts, so a Python thread pool plans
/// and flies in parallel; every object here is safe to share between threads.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <filesystem>

#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/paths.h"
#include "talon/core/rng.h"
#include "talon/critic/critic.h"
#include "talon/critic/features.h"
#include "talon/critic/grasp_cost.h"
#include "talon/critic/settings.h"
#include "talon/deploy/replanner.h"
#include "talon/deploy/session.h"
#include "talon/learn/prior.h"
#include "talon/mission/mission.h"
#include "talon/mission/run.h"
#include "talon/planner/pipeline.h"
#include "talon/planner/trajectory_file.h"
#include "talon/sim/report.h"
#include "talon/sim/settings.h"
#include "talon/sim/simulator.h"

namespace py = pybind11;

namespace talon::python {

namespace {

using Array = py::array_t<double>;

/// A JSON document as Python objects (dicts, lists, numbers).
py::object toPython(const nlohmann::ordered_json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

/// An (n x 3) array of points.
Array pointsArray(const std::vector<Vec3>& points) {
  Array a({static_cast<py::ssize_t>(points.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(points.size()); ++i)
    for (int k = 0; k < 3; ++k)
      m(i, k) = points[i][k];
  return a;
}

Array numbersArray(const std::vector<double>& values) {
  Array a(static_cast<py::ssize_t>(values.size()));
  auto m = a.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(values.size()); ++i)
    m(i) = values[i];
  return a;
}

scene::Condition toCondition(const VecX& c) {
  return scene::Condition::fromVector(c);
}

// Numbers and seeds are converted here, not by pybind11's argument casters, so that a wrong
// value of the right kind (a condition of 3 numbers, a negative seed, complex numbers) raises
// talon.InputError naming the argument, as the module documents, instead of pybind11's
// "TypeError: incompatible function arguments"; a value of another kind (None, text) is a
// TypeError naming the argument, as in Python.

/// Real numbers: a numpy array or a sequence (a complex one is refused: numpy would drop its
/// imaginary part).
VecX realVector(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::array>(value)) {
    const char kind = py::reinterpret_borrow<py::array>(value).dtype().kind();
    if (kind == 'c') throw InputError(what + ": complex numbers; give real numbers");
    if (kind == 'b') throw InputError(what + ": booleans; give real numbers");
  } else if (py::isinstance<py::sequence>(value) && !py::isinstance<py::str>(value)) {
    // Python's bool and complex, and numpy's scalars of those kinds (np.bool_ is no bool).
    const auto kind = [](const py::handle item) {
      if (py::isinstance<py::bool_>(item)) return 'b';
      if (PyComplex_Check(item.ptr())) return 'c';
      if (py::isinstance<py::array>(item) || py::hasattr(item, "dtype")) {
        const py::object dtype = item.attr("dtype");
        if (py::isinstance<py::dtype>(dtype)) return dtype.cast<py::dtype>().kind();
      }
      return 'f';
    };
    for (const py::handle item : py::reinterpret_borrow<py::sequence>(value)) {
      const char k = kind(item);
      if (k == 'b') throw InputError(what + ": booleans; give real numbers");
      if (k == 'c') throw InputError(what + ": complex numbers; give real numbers");
    }
  }
  try {
    return value.cast<VecX>();
  } catch (const py::cast_error&) {
    throw py::type_error(
        fmt::format("{}: expected real numbers, got {}", what,
                    py::str(value.get_type().attr("__name__")).cast<std::string>()));
  }
}

/// Exactly @p n real numbers.
VecX realVector(const py::handle& value, const std::string& what, int n) {
  VecX v = realVector(value, what);
  if (v.size() != n)
    throw InputError(fmt::format("{}: give {} numbers (got {})", what, n, v.size()));
  return v;
}

/// A seed: a Python int (not a bool) in [0, 2^64).
std::uint64_t seedOf(const py::handle& value, const std::string& what) {
  if (py::isinstance<py::bool_>(value)) throw InputError(what + ": give an integer, not a bool");
  if (!py::isinstance<py::int_>(value))
    throw py::type_error(
        fmt::format("{}: expected an integer, got {}", what,
                    py::str(value.get_type().attr("__name__")).cast<std::string>()));
  try {
    return value.cast<std::uint64_t>();
  } catch (const py::cast_error&) {
    throw InputError(fmt::format("{}: {} is not an integer in [0, 2^64)", what,
                                 py::str(value).cast<std::string>()));
  }
}

/// The session (deploy::Session: the pipeline, and on first use the prior, the critic, the
/// deployed planners and the simulator) and a pool of workspaces. Shared by every result it
/// makes.
class Planner : public std::enable_shared_from_this<Planner> {
 public:
  explicit Planner(deploy::SessionFiles files) : session_(std::move(files)) {}

  const deploy::Session& session() const { return session_; }
  const planner::Pipeline& pipeline() const { return session_.pipeline(); }
  const deploy::SessionFiles& files() const { return session_.files(); }

  /// A workspace from the pool or new.
  std::unique_ptr<opt::Workspace> takeWorkspace() const {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!pool_.empty()) {
        std::unique_ptr<opt::Workspace> w = std::move(pool_.back());
        pool_.pop_back();
        return w;
      }
    }
    return std::make_unique<opt::Workspace>(pipeline().makeWorkspace());
  }
  void giveBack(std::unique_ptr<opt::Workspace> w) const {
    std::lock_guard<std::mutex> lock(mutex_);
    pool_.push_back(std::move(w));
  }

 private:
  deploy::Session session_;
  mutable std::mutex mutex_;
  mutable std::vector<std::unique_ptr<opt::Workspace>> pool_;
};

/// A workspace borrowed from a Planner's pool for one scope.
class Borrowed {
 public:
  explicit Borrowed(const Planner& planner) : planner_(planner), w_(planner.takeWorkspace()) {}
  ~Borrowed() { planner_.giveBack(std::move(w_)); }
  Borrowed(const Borrowed&) = delete;
  Borrowed& operator=(const Borrowed&) = delete;
  opt::Workspace* get() { return w_.get(); }

 private:
  const Planner& planner_;
  std::unique_ptr<opt::Workspace> w_;
};

/// One plan, with the sampled trajectory it flies.
struct PlanOutput {
  std::shared_ptr<const Planner> planner;
  critic::GraspCostKind grasp_cost = critic::GraspCostKind::kPvo;
  planner::PlanResult plan;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();  ///< "deployment" report
  bool deployed = false;
  bool accepted = false;  ///< deployed: the critic accepted a trajectory
  traj::SampledTrajectory reference;
  std::vector<Vec3> ee_W;

  bool planned() const { return plan.planned() && plan.optimization.z.size() > 0; }
  void requirePlanned(const char* what) const {
    if (!planned())
      throw InputError(std::string(what) + ": the plan has no trajectory (" +
                       (plan.init.message.empty() ? plan.optimization.message : plan.init.message) +
                       ")");
  }
};

PlanOutput plan(const std::shared_ptr<const Planner>& self, const py::object& condition_value,
                const py::object& init, bool deploy, const std::string& grasp_cost, bool optimize) {
  const planner::Pipeline& pipeline = self->pipeline();
  const scene::Condition c =
      toCondition(realVector(condition_value, "condition", pipeline.scene().conditionSize()));
  if (const std::string why = pipeline.conditionProblem(c); !why.empty())
    throw InputError("condition: " + why);
  const critic::GraspCostKind cost = parseEnum<critic::GraspCostKind>(grasp_cost, "grasp_cost");

  // The initialization: a name, a trajectory file, or z0 itself.
  deploy::InitSpec spec;
  if (py::isinstance<py::str>(init)) {
    const std::string name = init.cast<std::string>();
    if (name.empty()) throw InputError("init: give 'prior', 'heuristic', a file or z0");
    spec = deploy::InitSpec::parse(name);
  } else {
    // Real numbers only (numpy would drop a complex z0's imaginary part, booleans become 0 / 1).
    const VecX z0 = realVector(init, "init: z0");
    if (z0.size() != pipeline.layout().size())
      throw InputError(fmt::format("init: z0 has {} entries, this planner's layout needs {}",
                                   z0.size(), pipeline.layout().size()));
    if (!z0.allFinite()) throw InputError("init: z0 has non-finite entries");
    if (const std::string why = opt::guessProblem(pipeline.optimizer(), z0); !why.empty())
      throw InputError("init: z0 cannot be optimized: " + why);
    spec = deploy::InitSpec::given(z0);
  }
  if (deploy && !(spec.kind == deploy::InitSpec::Kind::kPrior && spec.path.empty()))
    throw InputError("deploy=True starts from the Online prior: use init='prior'");
  if (deploy && !optimize)
    throw InputError("optimize=False gives an initialization as it is; deploy=True optimizes");

  PlanOutput out;
  out.planner = self;
  out.grasp_cost = cost;
  out.deployed = deploy;
  {
    py::gil_scoped_release release;
    const deploy::Session& session = self->session();
    Borrowed workspace(*self);
    if (deploy) {
      const deploy::Deployment d = session.deploy(c, cost, workspace.get());
      out.plan = d.plan;
      out.accepted = d.result.ok();
      out.extra["deployment"] = deploy::deploymentJson(d.result);
    } else {
      planner::PlanOptions options;
      options.optimize = optimize;
      out.plan = session.plan(c, spec, cost, workspace.get(), options);
    }
    planner::refuseUnoptimizable(out.plan);
    if (out.planned()) {
      out.reference = session.reference(c, out.plan.optimization.z);
      out.ee_W = pipeline.model().endEffectorPositions(out.reference);
    }
  }
  return out;
}

py::dict timingsDict(const PlanOutput& p) {
  py::dict d;
  d["load_ms"] = p.plan.timings.load_ms;
  d["init_ms"] = p.plan.timings.init_ms;
  d["solve_ms"] = p.plan.timings.solve_ms;
  d["inspect_ms"] = p.plan.timings.inspect_ms;
  if (p.deployed) {
    const auto& t = p.extra["deployment"];
    if (t.contains("timings_ms"))
      for (const auto& [k, v] : t["timings_ms"].items())
        d[py::str("deploy_" + k + "_ms")] = v.get<double>();
  }
  return d;
}

py::dict termsDict(const opt::TermValues& terms) {
  py::dict d;
  for (int k = 0; k < opt::kNumTerms; ++k)
    d[opt::termName(static_cast<opt::Term>(k))] = terms[k];
  return d;
}

/// A rollout: the outcome and the log as arrays.
struct Rollout {
  sim::Outcome outcome;
  std::vector<sim::LogRow> log;
  std::uint64_t seed = 0;
  std::string trajectory;
  std::string trajectory_checksum;  ///< planner::trajectoryChecksum of what was flown
  std::vector<NamedPath> inputs;    ///< the files it was made from (save_log never replaces one)
};

/// A log field over the rollout: an array of n values (one number per row) or n x k (k
/// numbers per row, sim::LogValue).
template <class T>
Array logField(const Rollout& r, T sim::LogRow::*member) {
  constexpr int k = sim::LogValue<T>::kCount;
  const auto n = static_cast<py::ssize_t>(r.log.size());
  Array a = k == 1 ? Array(n) : Array({n, py::ssize_t{k}});
  double* out = a.mutable_data();
  for (const sim::LogRow& row : r.log) {
    sim::LogValue<T>::put(row.*member, out);
    out += k;
  }
  return a;
}

/// A trajectory argument, a PlanResult or the path of a trajectory file (read and checked as
/// talon simulate reads it), as its condition, z and 100 Hz reference.
struct TrajectoryArg {
  scene::Condition condition;
  VecX z;
  traj::SampledTrajectory reference;
  std::string name;  ///< the file, or "<python>"
};

TrajectoryArg trajectoryArg(const Planner& planner, const py::object& trajectory,
                            const char* what) {
  if (py::isinstance<py::str>(trajectory)) {
    const std::string path = trajectory.cast<std::string>();
    planner::TrajectoryFile f;
    {
      py::gil_scoped_release release;
      f = planner::readTrajectoryFile(path, planner.pipeline());
    }
    return {f.condition, f.z, std::move(f.reference), path};
  }
  const PlanOutput& p = trajectory.cast<const PlanOutput&>();
  p.requirePlanned(what);
  return {p.plan.condition, p.plan.optimization.z, p.reference, "<python>"};
}

Rollout fly(const Planner& planner, const py::object& trajectory, std::uint64_t seed, bool log) {
  const TrajectoryArg t = trajectoryArg(planner, trajectory, "simulate");
  Rollout r;
  r.seed = seed;
  r.trajectory = t.name;
  r.trajectory_checksum = planner::trajectoryChecksum(t.condition, t.z);
  // Its planner's files (robot, scene, settings, models) and the trajectory file.
  r.inputs = planner.files().named();
  if (t.name != "<python>") r.inputs.push_back({"trajectory", t.name});
  py::gil_scoped_release release;
  deploy::FlyOptions options;
  if (log) options.log = &r.log;
  r.outcome = planner.session().fly(t.condition, t.z, seed, options);
  return r;
}

/// A trajectory's planner: the one that made a result, else the given one or a default.
std::shared_ptr<const Planner> plannerOf(const py::object& trajectory, const py::object& given) {
  if (py::isinstance<PlanOutput>(trajectory)) {
    const std::shared_ptr<const Planner>& own = trajectory.cast<const PlanOutput&>().planner;
    if (!given.is_none() && given.cast<std::shared_ptr<Planner>>() != own)
      throw InputError(
          "planner: this PlanResult was planned by another Planner (its robot and scene); "
          "leave planner out to use its own");
    return own;
  }
  if (!given.is_none()) return given.cast<std::shared_ptr<Planner>>();
  // A file without planner=: the default files' planner, loaded once per process (outside the
  // GIL; the lock keeps a second thread from loading it twice).
  static std::mutex m;
  static std::shared_ptr<const Planner> defaults;
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(m);
  if (!defaults) defaults = std::make_shared<const Planner>(deploy::SessionFiles{});
  return defaults;
}

/// Features beyond this are no trajectory's (they are metres, seconds, m/s and degrees).
constexpr double kMaxFeature = 1e6;
/// Conditions beyond this are refused, as the planner refuses them (max_waypoint_m of the
/// default optimizer settings; a Prior has no planner of its own).
const double kMaxConditionM = opt::OptimizerSettings{}.max_waypoint_m;

/// The critic with its settings and feature map for a planner's layout.
class CriticHandle {
 public:
  CriticHandle(const std::string& path, const std::string& settings_path)
      : critic_(critic::Critic::load(path)), settings_(critic::loadCriticSettings(settings_path)) {
    settings_.validate(settings_path);
  }
  const critic::Critic& critic() const { return critic_; }
  const critic::CriticSettings& settings() const { return settings_; }
  double tau() const { return critic_.threshold(settings_.score); }

 private:
  critic::Critic critic_;
  critic::CriticSettings settings_;
};

py::dict evaluationDict(const critic::CriticEvaluation& e, double tau,
                        const critic::HeadNames& heads) {
  py::dict d;
  d["score"] = e.score;
  d["energy"] = e.energy;
  d["tau"] = tau;
  d["accepted_score"] = e.score >= tau;
  for (int h = 0; h < critic::kHeads; ++h)  // p_contact, p_lift, p_complete for the grasp
    d[("p_" + heads[h]).c_str()] = e.probability(static_cast<critic::Head>(h));
  d["mean_logits"] = VecX(e.mean);
  d["spread_logits"] = VecX(e.spread);
  d["conservative_logits"] = VecX(e.conservative);
  return d;
}

}  // namespace

void defineModule(py::module_& m) {
  m.doc() =
      "Talon: whole-body aerial grasping (planner, prior, critic, MuJoCo simulator). "
      "See help(talon.Planner), help(talon.simulate).";
  m.attr("__version__") = TALON_VERSION;
  m.attr("source_dir") = TALON_SOURCE_DIR;
  m.attr("data_dir") = dataRoot();

  // Bad input (a file, a field, a condition) is a ValueError subclass naming the problem. The
  // message may quote a damaged file's bytes: invalid UTF-8 is replaced, never lost. An argument
  // of the wrong type is a TypeError.
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      const std::string what = e.what();
      PyObject* text =
          PyUnicode_DecodeUTF8(what.data(), static_cast<py::ssize_t>(what.size()), "replace");
      PyErr_SetObject(input_error.ptr(), text);
      Py_XDECREF(text);
    } catch (const py::cast_error& e) {
      PyErr_SetString(PyExc_TypeError, e.what());
    }
  });

  // The classes that signatures name are registered before the functions that return them, so
  // that help() shows talon.PlanResult / talon.Rollout rather than the C++ type.
  py::class_<PlanOutput> plan_result(m, "PlanResult",
                                     "One plan: z, J, status, timings, the sampled trajectory.");
  py::class_<Rollout> rollout(m, "Rollout",
                              "A closed-loop rollout: the outcome and the log (100 Hz).");

  py::class_<Planner, std::shared_ptr<Planner>>(m, "Planner", R"doc(
The planning pipeline: robot, scene, optimizer and heuristic files (the repository's defaults
unless given), plus the prior, critic and simulator files it loads on first use.

    planner = talon.Planner()                       # defaults
    planner = talon.Planner(scene="config/scenes/grasp.yaml")
    planner = talon.Planner(task="gate")            # the gate task's files (as --task gate)
    r = planner.plan(c, init="prior")               # c: 6 numbers (start, end; local frame),
                                                    # 8 for the gate (+ roll, pitch [rad])
    r = planner.plan(c, deploy=True)                # prior -> optimizer -> critic, retries
)doc")
      .def(py::init([](const std::string& robot, const std::string& scene,
                       const std::string& optimizer, const std::string& heuristic,
                       const std::string& prior, const std::string& critic,
                       const std::string& critic_config, const std::string& sim,
                       const std::string& deploy_config, const std::string& task) {
             // A task's files first (its scene, optimizer settings and models), then the ones
             // given.
             deploy::SessionFiles f =
                 task.empty()
                     ? deploy::SessionFiles{}
                     : deploy::SessionFiles::forTask(parseEnum<scene::TaskKind>(task, "task"));
             if (!robot.empty()) f.planner.robot = robot;
             if (!scene.empty()) f.planner.scene = scene;
             if (!optimizer.empty()) f.planner.optimizer = optimizer;
             if (!heuristic.empty()) f.planner.heuristic = heuristic;
             if (!prior.empty()) f.prior = prior;
             if (!critic.empty()) f.critic = critic;
             if (!critic_config.empty()) f.critic_config = critic_config;
             if (!sim.empty()) f.sim = sim;
             if (!deploy_config.empty()) f.deploy_config = deploy_config;
             return std::make_shared<Planner>(std::move(f));
           }),
           py::arg("robot") = "", py::arg("scene") = "", py::arg("optimizer") = "",
           py::arg("heuristic") = "", py::arg("prior") = "", py::arg("critic") = "",
           py::arg("critic_config") = "", py::arg("sim") = "", py::arg("deploy_config") = "",
           py::arg("task") = "")
      .def(
          "plan",
          [](const std::shared_ptr<Planner>& self, const py::object& condition,
             const py::object& init, bool deploy, const std::string& grasp_cost,
             bool optimize) { return plan(self, condition, init, deploy, grasp_cost, optimize); },
          py::arg("condition"), py::arg("init") = "prior", py::arg("deploy") = false,
          py::arg("grasp_cost") = "pvo", py::arg("optimize") = true, R"doc(
Plans one grasp. condition: the 6-vector c = [start; end] platform positions relative to the
grasp point [m]. init: 'prior' (the Online prior), 'heuristic', a trajectory file path, or z0
itself (a numpy vector of the layout's size). deploy=True: the deployed planner (the prior's
prediction, the optimizer, the critic's accept-or-retry rule; needs init='prior').
grasp_cost: 'pvo' or 'eac'. optimize=False: the initialization as it is (e.g. an edited z0),
with its objective and inspection, status 'not_optimized'. The GIL is released while
planning.)doc")
      .def(
          "condition",
          [](const Planner& self, const py::object& start, const py::object& end) -> VecX {
            const Vec3 start_W = realVector(start, "condition: start_W", 3);
            const Vec3 end_W = realVector(end, "condition: end_W", 3);
            if (!start_W.allFinite() || !end_W.allFinite())
              throw InputError("condition: start_W and end_W must be finite");
            return self.pipeline().condition(start_W, end_W).vector();
          },
          py::arg("start_W"), py::arg("end_W"),
          "The local condition of world start and end platform positions [m].")
      .def(
          "condition_problem",
          [](const Planner& self, const py::object& c) {
            return self.pipeline().conditionProblem(toCondition(realVector(
                c, "condition_problem: condition", self.pipeline().scene().conditionSize())));
          },
          py::arg("condition"), "Why a condition cannot be planned ('' when it can).")
      .def(
          "sample_conditions",
          [](const Planner& self, const py::object& seed_value, const py::object& count_given,
             const py::object& first_value) {
            const std::uint64_t seed = seedOf(seed_value, "seed");
            const std::uint64_t first = seedOf(first_value, "first");
            // True is an int to Python: a count must be a real integer.
            if (py::isinstance<py::bool_>(count_given) || !py::isinstance<py::int_>(count_given))
              throw InputError("count: give an integer");
            const long long count_value = count_given.cast<long long>();
            if (count_value < 0 || count_value > 10000000)
              throw InputError("count must be in [0, 1e7]");
            const int count = static_cast<int>(count_value);
            if (first >
                std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(count))
              throw InputError("first + count is beyond the last condition index");
            MatX c(count, self.pipeline().scene().conditionSize());
            {
              py::gil_scoped_release release;
              for (int k = 0; k < count; ++k)
                c.row(k) = self.pipeline().sampleCondition(seed, first + k).vector().transpose();
            }
            return c;
          },
          py::arg("seed"), py::arg("count"), py::arg("first") = 0,
          "Conditions first .. first+count-1 of the scene's sampler with seed (count x the "
          "scene's condition size: 6 for the grasp, 8 for the gate).")
      .def_property_readonly(
          "scene",
          [](const Planner& self) { return toPython(planner::sceneJson(self.pipeline().scene())); })
      .def_property_readonly(
          "grasp_point",
          [](const Planner& self) -> Vec3 { return self.pipeline().scene().graspPoint(); })
      .def_property_readonly(
          "tau_J",
          [](const Planner& self) { return self.pipeline().optimizer().calibration.tau_J; })
      .def_property_readonly("z_size",
                             [](const Planner& self) { return self.pipeline().layout().size(); })
      .def_property_readonly("pieces",
                             [](const Planner& self) { return self.pipeline().layout().pieces(); })
      .def_property_readonly("files",
                             [](const Planner& self) {
                               py::dict d;
                               const deploy::SessionFiles& f = self.files();
                               d["robot"] = f.planner.robot;
                               d["scene"] = f.planner.scene;
                               d["optimizer"] = f.planner.optimizer;
                               d["heuristic"] = f.planner.heuristic;
                               d["prior"] = f.prior;
                               d["critic"] = f.critic;
                               d["critic_config"] = f.critic_config;
                               d["sim"] = f.sim;
                               d["deploy_config"] = f.deploy_config;
                               return d;
                             })
      .def("__repr__", [](const Planner& self) {
        return fmt::format("talon.Planner(scene='{}', z_size={})", self.files().planner.scene,
                           self.pipeline().layout().size());
      });

  plan_result
      .def_property_readonly("planned", &PlanOutput::planned,
                             "An initial guess was made and optimized.")
      .def_property_readonly(
          "passed", [](const PlanOutput& p) { return p.plan.passed(); },
          "J (or its penalty part) <= tau_J.")
      .def_property_readonly(
          "usable", [](const PlanOutput& p) { return p.plan.usable(); },
          "The 1 ms inspection found it within every limit.")
      .def_property_readonly(
          "failure", [](const PlanOutput& p) { return p.plan.report.failure; },
          "Why it is not usable ('' when it is).")
      .def_property_readonly(
          "accepted",
          [](const PlanOutput& p) -> py::object {
            if (!p.deployed) return py::none();
            return py::bool_(p.accepted);
          },
          "deploy=True: the critic accepted a trajectory (None otherwise).")
      .def_property_readonly("status",
                             [](const PlanOutput& p) -> std::string {
                               if (!p.plan.planned()) return "init_failed";
                               return opt::statusName(p.plan.optimization.status);
                             })
      .def_property_readonly("message",
                             [](const PlanOutput& p) {
                               return p.plan.planned() ? p.plan.optimization.message
                                                       : p.plan.init.message;
                             })
      .def_property_readonly(
          "method", [](const PlanOutput& p) { return p.plan.init.method; },
          "The initializer that made z0.")
      .def_property_readonly("grasp_cost",
                             [](const PlanOutput& p) { return enumName(p.grasp_cost); })
      .def_property_readonly("condition",
                             [](const PlanOutput& p) -> VecX { return p.plan.condition.vector(); })
      .def_property_readonly(
          "z", [](const PlanOutput& p) -> VecX { return p.plan.optimization.z; },
          "The optimized z (waypoints [m], then durations [s]).")
      .def_property_readonly(
          "z0", [](const PlanOutput& p) -> VecX { return p.plan.init.z; }, "The initialization.")
      .def_property_readonly("J", [](const PlanOutput& p) { return p.plan.optimization.objective; })
      .def_property_readonly(
          "penalty_J", [](const PlanOutput& p) { return p.plan.optimization.penalty_objective; })
      .def_property_readonly(
          "terms", [](const PlanOutput& p) { return termsDict(p.plan.optimization.terms); })
      .def_property_readonly("iterations",
                             [](const PlanOutput& p) { return p.plan.optimization.iterations; })
      .def_property_readonly("grasp_errors",
                             [](const PlanOutput& p) {
                               py::dict d;
                               d["position_m"] = p.plan.optimization.grasp.position_m;
                               d["velocity_m_s"] = p.plan.optimization.grasp.velocity_m_s;
                               d["thrust_direction_deg"] =
                                   p.plan.optimization.grasp.thrust_direction_deg;
                               return d;
                             })
      .def_property_readonly("timings", &timingsDict, "Wall time per stage [ms].")
      .def_property_readonly(
          "deployment",
          [](const PlanOutput& p) -> py::object {
            if (!p.deployed) return py::none();
            return toPython(p.extra["deployment"]);
          },
          "deploy=True: calls, timings and each attempt's verdict.")
      .def_property_readonly("grasp_time",
                             [](const PlanOutput& p) { return p.reference.grasp_time_s; })
      .def_property_readonly("duration", [](const PlanOutput& p) { return p.reference.duration(); })
      .def_property_readonly(
          "t",
          [](const PlanOutput& p) {
            std::vector<double> t(p.reference.size());
            for (int k = 0; k < p.reference.size(); ++k)
              t[k] = p.reference.time(k);
            return numbersArray(t);
          },
          "Sample times (100 Hz) [s].")
      .def_property_readonly(
          "platform", [](const PlanOutput& p) { return pointsArray(p.reference.p_b); },
          "Platform position per sample (N x 3) [m].")
      .def_property_readonly("velocity",
                             [](const PlanOutput& p) { return pointsArray(p.reference.v_b); })
      .def_property_readonly("acceleration",
                             [](const PlanOutput& p) { return pointsArray(p.reference.a_b); })
      .def_property_readonly(
          "ee", [](const PlanOutput& p) { return pointsArray(p.ee_W); },
          "End-effector position per sample, world (N x 3) [m].")
      .def_property_readonly(
          "ee_D", [](const PlanOutput& p) { return pointsArray(p.reference.p_D); },
          "End-effector position in the delta frame (N x 3) [m].")
      .def(
          "save",
          [](const PlanOutput& p, const std::string& path) {
            p.requirePlanned("save");
            if (path.empty()) throw InputError("save: empty path");
            py::gil_scoped_release release;
            p.planner->session().save(path, p.plan, p.grasp_cost, p.extra);
          },
          py::arg("path"), "Writes the trajectory file (what talon plan --out writes).")
      .def("__repr__", [](const PlanOutput& p) {
        if (!p.planned()) return fmt::format("talon.PlanResult(status='init_failed')");
        return fmt::format(
            "talon.PlanResult(status='{}', J={:.2f}, passed={}, usable={}{})",
            opt::statusName(p.plan.optimization.status), p.plan.optimization.objective,
            p.plan.passed() ? "True" : "False", p.plan.usable() ? "True" : "False",
            p.deployed ? fmt::format(", accepted={}", p.accepted ? "True" : "False") : "");
      });

  // The grasp's first two events by name (contact, lift); any task's by events.
  const auto grasp_event = [](int event, const char* name) {
    return [event, name](const Rollout& r) {
      if (r.outcome.task != scene::TaskKind::kGrasp)
        throw InputError(fmt::format("{} is the grasp's event; this {} rollout has events {}", name,
                                     enumName(r.outcome.task), sim::eventsText(r.outcome)));
      return r.outcome.events[event];
    };
  };
  rollout.def_property_readonly("complete", [](const Rollout& r) { return r.outcome.complete(); })
      .def_property_readonly("contact", grasp_event(sim::kContactEvent, "contact"))
      .def_property_readonly("lift", grasp_event(sim::kLiftEvent, "lift"))
      .def_property_readonly("task", [](const Rollout& r) { return enumName(r.outcome.task); })
      .def_property_readonly(
          "events",
          [](const Rollout& r) {
            py::dict d;
            const auto names = scene::taskEventNames(r.outcome.task);
            for (int e = 0; e < scene::kTaskEvents; ++e)
              d[names[e]] = r.outcome.events[e];
            return d;
          },
          "The task's execution events in order, name -> bool (grasp: contact, lift, complete; "
          "gate: crossed, clear, complete).")
      .def_property_readonly("failure",
                             [](const Rollout& r) { return sim::failureName(r.outcome.failure); })
      .def_property_readonly("detail", [](const Rollout& r) { return r.outcome.detail; })
      .def_property_readonly("seed", [](const Rollout& r) { return r.seed; })
      .def_property_readonly(
          "outcome",
          [](const Rollout& r) {
            return toPython(
                sim::outcomeJson(r.outcome, r.trajectory, r.seed, r.trajectory_checksum));
          },
          "Every outcome field (as talon simulate --out writes it).");
#define TALON_LOG_PROPERTY(type, member, name, columns, decimals, doc) \
  rollout.def_property_readonly(                                       \
      name, [](const Rollout& r) { return logField(r, &sim::LogRow::member); }, doc);
  TALON_LOG_FIELDS(TALON_LOG_PROPERTY)
#undef TALON_LOG_PROPERTY
  rollout
      .def(
          "save_log",
          [](const Rollout& r, const std::string& path) {
            if (path.empty()) throw InputError("save_log: empty path");
            refuseOverlappingFiles({{"save_log", path}}, r.inputs);
            writeFileAtomic(path, sim::logCsv(r.log));
          },
          py::arg("path"), "Writes the log CSV (what talon simulate --log writes).")
      .def("__repr__", [](const Rollout& r) {
        return fmt::format("talon.Rollout(complete={}, failure='{}', seed={})",
                           r.outcome.complete() ? "True" : "False",
                           sim::failureName(r.outcome.failure), r.seed);
      });

  m.def(
      "simulate",
      [](const py::object& trajectory, const py::object& seed_value, const py::object& planner,
         bool log) {
        const std::uint64_t seed = seedOf(seed_value, "seed");
        const std::shared_ptr<const Planner> p = plannerOf(trajectory, planner);
        {
          py::gil_scoped_release release;  // the first call compiles the MuJoCo model
          p->session().simulator();
        }
        return fly(*p, trajectory, seed, log);
      },
      py::arg("trajectory"), py::arg("seed") = 0, py::arg("planner") = py::none(),
      py::arg("log") = true, R"doc(
Flies a trajectory in the MuJoCo simulator: a PlanResult, or the path of a trajectory file
(checked as talon simulate checks it). seed draws the object's mass, friction and placement.
The GIL is released during the rollout.)doc");

  m.def(
      "mission",
      [](const std::string& file, const py::object& seed_value) {
        const std::uint64_t seed = seedOf(seed_value, "seed");
        const std::string path =
            std::filesystem::exists(file) || file.find('/') != std::string::npos
                ? file
                : mission::missionPath(file);
        const mission::Mission m = mission::loadMission(path);
        nlohmann::ordered_json doc;
        {
          py::gil_scoped_release release;  // every leg planned and flown
          doc = mission::missionJson(mission::flyMission(m, {}, seed));
        }
        return toPython(doc);
      },
      py::arg("file"), py::arg("seed") = 0, R"doc(
Plans and flies a mission (talon mission): a mission file, or the name of one in
config/missions ("collect-the-boxes", "cycle-grasp"). Every leg is planned with the deployed
planner of its task and all legs are flown in one continuous MuJoCo rollout; seed draws each
object's yaw and each leg's perception error. Returns the mission.json document as a dict:
"legs" (kind, object, success, offset_m, planning_ms, calls, failure, detail, ...), "success",
"flight_s", "planning_ms", "objects" (start and end of each). The GIL is released.)doc");

  m.def(
      "moving",
      [](int condition, double speed, const py::object& seed_value, bool change, bool replan) {
        const std::uint64_t seed = seedOf(seed_value, "seed");
        if (condition < 0) throw InputError("moving: condition must be >= 0");
        if (seed >
            std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(condition))
          throw InputError("moving: seed + condition (the simulator's seed) would pass 2^64 - 1");
        if (!std::isfinite(speed) || speed < 0.0)
          throw InputError("moving: speed must be a finite speed >= 0 m/s");
        nlohmann::ordered_json doc;
        {
          py::gil_scoped_release release;  // planned and replanned while it flies
          const deploy::Session session(deploy::SessionFiles::forTask(scene::TaskKind::kMoving));
          const scene::Condition c = deploy::movingCondition(
              session.pipeline(), seed, static_cast<std::uint64_t>(condition), speed);
          doc = deploy::movingJson(
              deploy::flyMoving(session, c, seed + static_cast<std::uint64_t>(condition), change,
                                replan),
              c, seed, replan);
        }
        return toPython(doc);
      },
      py::arg("condition") = 0, py::arg("speed") = 0.3, py::arg("seed") = 0,
      py::arg("change") = false, py::arg("replan") = true, R"doc(
Grasps a moving box (talon moving; config/scenes/moving.yaml): condition index `condition` of
the scene's sampler with seed `seed`, the box's speed set to `speed` m/s along the drawn
heading; with change=True the cart changes speed and heading once during the approach. The
robot plans from the observed box at t = 0 and, with replan=True, replans at 50 Hz while it
flies (replan=False: one plan, open loop). Returns the moving.json document as a dict:
"outcome", "plans" (each plan's time, solve_ms, iterations, result, jumps at its switch,
predicted grasp point), "change", "method". The GIL is released.)doc");

  py::class_<learn::TrajectoryPrior>(m, "Prior", "The trajectory prior f_theta (an MLP c -> z0).")
      .def(py::init([](const std::string& path) { return learn::TrajectoryPrior::load(path); }),
           py::arg("path") = learn::defaultOnlinePriorPath())
      .def(
          "predict",
          [](const learn::TrajectoryPrior& prior, const py::array_t<double>& c) -> py::object {
            const py::buffer_info b = c.request();
            const int n = prior.mlp().inputSize();
            if (b.ndim == 1) {
              if (b.shape[0] != n)
                throw InputError(fmt::format("predict: a condition has {} entries", n));
              const VecX v = c.cast<VecX>();
              if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxConditionM)
                throw InputError(fmt::format(
                    "predict: conditions must be finite and within +-{:g} m", kMaxConditionM));
              py::gil_scoped_release release;
              VecX z = prior.predict(v);
              py::gil_scoped_acquire acquire;
              return py::cast(z);
            }
            if (b.ndim != 2 || b.shape[1] != n)
              throw InputError(
                  fmt::format("predict: give one condition ({0},) or a batch (n, {0})", n));
            const MatX cs = c.cast<MatX>();
            if (!cs.allFinite() || (cs.size() > 0 && cs.cwiseAbs().maxCoeff() > kMaxConditionM))
              throw InputError(fmt::format("predict: conditions must be finite and within +-{:g} m",
                                           kMaxConditionM));
            MatX z(0, prior.predict(VecX::Zero(n)).size());
            {
              py::gil_scoped_release release;
              for (int i = 0; i < cs.rows(); ++i) {
                const VecX zi = prior.predict(VecX(cs.row(i).transpose()));
                if (i == 0) z.resize(cs.rows(), zi.size());
                z.row(i) = zi.transpose();
              }
            }
            return py::cast(z);
          },
          py::arg("condition"),
          "z0 = f(c) for one condition (c,) or a batch (n, c); c = 6 for the grasp, 8 for the "
          "gate.")
      .def_property_readonly("metadata",
                             [](const learn::TrajectoryPrior& p) { return p.metadata(); });

  py::class_<CriticHandle>(m, "Critic", "The Execution-Aware Critic (ensemble and score).")
      .def(py::init<const std::string&, const std::string&>(),
           py::arg("path") = critic::defaultCriticModelPath(),
           py::arg("settings") = critic::defaultCriticPath())
      .def_property_readonly("tau", &CriticHandle::tau, "tau_EAC, the acceptance threshold.")
      .def_property_readonly("feature_size",
                             [](const CriticHandle& h) { return h.critic().inputSize(); })
      .def(
          "score_features",
          [](const CriticHandle& h, const VecX& psi, bool gradient) {
            if (psi.size() != h.critic().inputSize())
              throw InputError(fmt::format("score_features: {} features, the critic takes {}",
                                           psi.size(), h.critic().inputSize()));
            if (!psi.allFinite() || psi.cwiseAbs().maxCoeff() > kMaxFeature)
              throw InputError(fmt::format(
                  "score_features: features must be finite and within +-{:g}", kMaxFeature));
            const critic::CriticEvaluation e =
                h.critic().evaluate(psi, h.settings().score, gradient);
            py::dict d = evaluationDict(e, h.tau(), h.critic().heads());
            if (gradient) d["score_gradient"] = VecX(-e.energy_gradient);
            return d;
          },
          py::arg("features"), py::arg("gradient") = false,
          "The verdict on features Psi; gradient=True adds d score / d Psi.")
      .def(
          "score",
          [](const CriticHandle& h, const py::object& trajectory, const py::object& planner_arg,
             bool gradient, const py::object& condition, const py::object& z) {
            const std::shared_ptr<const Planner> p = plannerOf(trajectory, planner_arg);
            VecX c;
            VecX zz;
            if (!trajectory.is_none() && (!condition.is_none() || !z.is_none()))
              throw InputError("score: give a trajectory or condition and z, not both");
            if (trajectory.is_none()) {
              if (condition.is_none() || z.is_none())
                throw InputError("score: give a trajectory, or condition and z");
              c = realVector(condition, "score: condition", p->pipeline().scene().conditionSize());
              zz = z.cast<VecX>();
            } else {
              const TrajectoryArg t = trajectoryArg(*p, trajectory, "score");
              c = t.condition.vector();
              zz = t.z;
            }
            if (const std::string why = p->pipeline().conditionProblem(toCondition(c));
                !why.empty())
              throw InputError("score: condition: " + why);
            if (const std::string why = opt::guessProblem(p->pipeline().optimizer(), zz);
                !why.empty())
              throw InputError("score: z: " + why);
            critic::CriticEvaluation e;
            VecX psi, grad_z;
            {
              py::gil_scoped_release release;
              const planner::Pipeline& pipeline = p->pipeline();
              const critic::FeatureMap features(h.critic().features(), pipeline.layout(),
                                                pipeline.robot(), pipeline.scene());
              traj::MincoS3 minco;
              MatX jacobian;
              pipeline.model().buildTrajectory(toCondition(c), zz, &minco);
              e = critic::judgeTrajectory(h.critic(), h.settings().score, features, toCondition(c),
                                          zz, &minco, gradient, &psi,
                                          gradient ? &jacobian : nullptr);
              if (gradient) grad_z = -(jacobian.transpose() * e.energy_gradient);
            }
            py::dict d = evaluationDict(e, h.tau(), h.critic().heads());
            d["features"] = psi;
            if (gradient) d["score_gradient_z"] = grad_z;
            return d;
          },
          py::arg("trajectory") = py::none(), py::arg("planner") = py::none(),
          py::arg("gradient") = false, py::arg("condition") = py::none(), py::arg("z") = py::none(),
          R"doc(The critic's verdict on a PlanResult, a trajectory file, or condition and z (with
planner): score, energy, conservative probabilities, the features; gradient=True adds
d score / d z.)doc");
}

}  // namespace talon::python

PYBIND11_MODULE(_talon, m) {
  talon::python::defineModule(m);
}
