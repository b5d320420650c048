#include "talon/deploy/replanner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "talon/core/error.h"
#include "talon/opt/optimizer.h"
#include "talon/sim/report.h"

namespace talon::deploy {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

ObjectEstimate estimateObject(const std::vector<sim::ObjectObservation>& seen, double t_s,
                              double window_s) {
  // Least squares p(t) = a + b (t - t_s) over the window, per axis.
  double n = 0.0, st = 0.0, stt = 0.0;
  Vec3 sp = Vec3::Zero(), stp = Vec3::Zero();
  for (auto it = seen.rbegin(); it != seen.rend(); ++it) {
    if (it->t_s > t_s + 1e-9) continue;
    if (it->t_s < t_s - window_s - 1e-9) break;
    const double dt = it->t_s - t_s;
    n += 1.0;
    st += dt;
    stt += dt * dt;
    sp += it->p_W;
    stp += dt * it->p_W;
  }
  ObjectEstimate e;
  const double det = n * stt - st * st;
  if (n < 2.0 || !(det > 1e-12)) return e;
  e.ok = true;
  e.v_W = (n * stp - st * sp) / det;
  e.p_W = (sp - e.v_W * st) / n;
  e.v_W.z() = 0.0;
  return e;
}

RecedingHorizon::RecedingHorizon(const planner::Pipeline& pipeline,
                                 const std::vector<planner::PriorInitializer>& candidates,
                                 const DeploySettings& settings, const Vec3& start_W,
                                 const Vec3& end_W, double reference_rate_hz, bool replan)
    : pipeline_(pipeline),
      candidates_(candidates),
      replan_model_(pipeline.model().withIterationLimit(settings.replan_max_iterations)),
      workspace_(pipeline.model()),
      settings_(settings),
      start_W_(start_W),
      end_W_(end_W),
      rate_hz_(reference_rate_hz),
      replan_(replan),
      window_s_(pipeline.scene().motion.estimate_window_s) {
  if (pipeline.scene().task != scene::TaskKind::kMoving)
    throw InputError("receding-horizon replanning needs the moving task's scene, not the " +
                     std::string(enumName(pipeline.scene().task)) + " task's");
  if (candidates_.empty()) throw InputError("receding-horizon replanning needs a prior");
}

sim::Reference RecedingHorizon::hover() const {
  sim::Reference r;
  r.rate_hz = rate_hz_;
  const Vec3 home = pipeline_.robot().delta.home_D_m;
  for (int k = 0; k < 2; ++k) {
    r.p_b.push_back(start_W_);
    r.p_D.push_back(home);
    for (auto* v : {&r.v_b, &r.a_b, &r.j_b, &r.v_D})
      v->push_back(Vec3::Zero());
  }
  r.grasp_time_s = 1.0e3;  // the gripper never closes on a hover
  return r;
}

scene::Condition RecedingHorizon::conditionAt(
    double t_s, double switch_s, const ObjectEstimate& object, const Vec3& start_W,
    const std::optional<scene::Condition::Motion>& motion) const {
  const scene::Scene& scene = pipeline_.scene();
  scene::Condition c =
      scene::Condition::of(scene.worldToLocal(start_W), scene.worldToLocal(end_W_), VecX(2));
  c.task << object.v_W.x(), object.v_W.y();
  // Where the object will be at the switch (the plan's time 0), from the scene's pose.
  c.object_shift_m = object.p_W + (switch_s - t_s) * object.v_W - scene.object.center_W_m;
  c.start_motion = motion;
  return c;
}

planner::InitResult RecedingHorizon::priorGuess(const planner::PriorInitializer& prior,
                                                const scene::Condition& c) const {
  scene::Condition seen = c;
  seen.start_local_m -= c.object_shift_m;
  seen.end_local_m -= c.object_shift_m;
  planner::InitResult guess = prior.initialize(seen);
  if (!guess.ok) return guess;
  const traj::ZLayout layout = pipeline_.layout();
  for (int i = 0; i < layout.waypoints(); ++i)
    layout.platform(guess.z, i) += c.object_shift_m;
  return guess;
}

VecX RecedingHorizon::shiftedGuess(double switch_s, const scene::Condition& c) const {
  const traj::ZLayout layout = pipeline_.layout();
  const Plan& p = *current_;
  const double tau = switch_s - p.switch_s;  // into the current plan
  const double t_g = layout.graspTime(p.z);
  const int g = layout.graspWaypoint();
  VecX z = p.z;
  // Pieces 1 .. g share the time left before the grasp; the waypoints between them lie on the
  // current plan; the grasp waypoint follows the re-predicted grasp point; the rest is kept.
  const double left = t_g - tau;
  for (int i = 0; i < g; ++i)
    layout.duration(z, i) = left / g;
  for (int i = 0; i + 1 < g; ++i) {
    const Vec6 q = p.minco.position(tau + left * (i + 1) / g);
    layout.waypoint(z, i) = q;
  }
  const scene::Scene& scene = pipeline_.scene();
  const Vec3 moved = scene.graspPointAt(c, left) - scene.graspPointAt(p.condition, t_g);
  layout.platform(z, g - 1) += moved;
  return z;
}

std::optional<sim::Reference> RecedingHorizon::update(
    double t_s, const std::vector<sim::ObjectObservation>& observations,
    const sim::Reference& flying) {
  if (t_s < 0.0) return std::nullopt;
  if (current_ && (!replan_ || t_s + 1e-9 < next_replan_s_)) return std::nullopt;
  const ObjectEstimate object = estimateObject(observations, t_s, window_s_);
  if (!object.ok) return std::nullopt;
  if (!current_) return firstPlan(t_s, object, flying);
  next_replan_s_ += 1.0 / settings_.replan_rate_hz;
  return replan(t_s, object, flying);
}

std::optional<sim::Reference> RecedingHorizon::firstPlan(double t_s, const ObjectEstimate& object,
                                                         const sim::Reference& flying) {
  const auto t0 = std::chrono::steady_clock::now();
  ReplanRecord rec;
  rec.first = true;
  rec.t_s = t_s;
  // The robot hovers until the plan is ready: it switches in at the next reference sample.
  const int k = std::max(1, static_cast<int>(std::ceil(t_s * rate_hz_ - 1e-9)));
  rec.switch_s = k / rate_hz_;
  const scene::Condition c = conditionAt(t_s, rec.switch_s, object, start_W_, std::nullopt);
  for (const planner::PriorInitializer& candidate : candidates_) {
    const planner::InitResult guess = priorGuess(candidate, c);
    if (!guess.ok) continue;
    const opt::OptimizationResult r = opt::optimize(pipeline_.model(), c, guess.z, workspace_);
    rec.iterations += r.iterations;
    if (!r.passed) continue;
    Plan plan{c, r.z, rec.switch_s, {}};
    pipeline_.model().buildTrajectory(c, plan.z, &plan.minco);
    rec.result = "switched";
    rec.grasp_point_W = pipeline_.scene().graspPointAt(c, r.grasp_time_s);
    rec.grasp_time_s = rec.switch_s + r.grasp_time_s;
    sim::Reference next = splice(flying, plan, &rec);
    current_ = std::move(plan);
    next_replan_s_ = t_s + 1.0 / settings_.replan_rate_hz;
    rec.solve_ms = msSince(t0);
    records_.push_back(rec);
    return next;
  }
  rec.result = "failed";
  rec.solve_ms = msSince(t0);
  records_.push_back(rec);
  return std::nullopt;
}

std::optional<sim::Reference> RecedingHorizon::replan(double t_s, const ObjectEstimate& object,
                                                      const sim::Reference& flying) {
  const auto t0 = std::chrono::steady_clock::now();
  const traj::ZLayout layout = pipeline_.layout();
  const Plan& p = *current_;
  const int k = static_cast<int>(std::ceil((t_s + settings_.replan_deadline_s) * rate_hz_ - 1e-9));
  const double switch_s = k / rate_hz_;
  const double t_g = p.switch_s + layout.graspTime(p.z);
  // Too close to the grasp (or past it), or beyond the reference: the current plan flies on.
  if (switch_s > t_g - settings_.replan_stop_before_s || k >= flying.size() - 1)
    return std::nullopt;
  ReplanRecord rec;
  rec.t_s = t_s;
  rec.switch_s = switch_s;
  const double tau = switch_s - p.switch_s;
  scene::Condition::Motion motion;
  const Vec6 q = p.minco.position(tau);
  motion.p_D = q.tail<3>();
  motion.v = p.minco.velocity(tau);
  motion.a = p.minco.acceleration(tau);
  const scene::Condition c = conditionAt(t_s, switch_s, object, q.head<3>(), motion);
  opt::OptimizationResult r =
      opt::optimize(replan_model_, c, shiftedGuess(switch_s, c), workspace_);
  rec.iterations = r.iterations;
  if (!r.passed) {
    const planner::InitResult guess = priorGuess(candidates_.front(), c);
    if (guess.ok) {
      r = opt::optimize(replan_model_, c, guess.z, workspace_);
      rec.iterations += r.iterations;
      rec.fallback = true;
    }
  }
  if (!r.passed) {
    rec.result = "failed";
    rec.solve_ms = msSince(t0);
    records_.push_back(rec);
    return std::nullopt;
  }
  Plan plan{c, r.z, switch_s, {}};
  replan_model_.buildTrajectory(c, plan.z, &plan.minco);
  rec.grasp_point_W = pipeline_.scene().graspPointAt(c, r.grasp_time_s);
  rec.grasp_time_s = switch_s + r.grasp_time_s;
  sim::Reference next = splice(flying, plan, &rec);
  rec.solve_ms = msSince(t0);
  if (rec.solve_ms > 1e3 * settings_.replan_deadline_s) {
    rec.result = "late";
    records_.push_back(rec);
    return std::nullopt;
  }
  rec.result = "switched";
  records_.push_back(rec);
  current_ = std::move(plan);
  return next;
}

sim::Reference RecedingHorizon::splice(const sim::Reference& flying, const Plan& plan,
                                       ReplanRecord* record) const {
  const int k = static_cast<int>(std::lround(plan.switch_s * rate_hz_));
  // The state flown at the switch: the current plan's (exact), or the hover's.
  Vec6 p0, v0, a0;
  if (current_) {
    const double tau = plan.switch_s - current_->switch_s;
    p0 = current_->minco.position(tau);
    v0 = current_->minco.velocity(tau);
    a0 = current_->minco.acceleration(tau);
  } else {
    p0 << flying.p_b.back(), flying.p_D.back();
    v0.setZero();
    a0.setZero();
  }
  record->jump_p = (plan.minco.position(0.0) - p0).cwiseAbs().maxCoeff();
  record->jump_v = (plan.minco.velocity(0.0) - v0).cwiseAbs().maxCoeff();
  record->jump_a = (plan.minco.acceleration(0.0) - a0).cwiseAbs().maxCoeff();
  // A hover shorter than the switch is held at its end: pad it to the switch sample.
  sim::Reference before = flying;
  while (before.size() <= k) {
    for (auto* v : {&before.p_b, &before.p_D})
      v->push_back(v->back());
    for (auto* v : {&before.v_b, &before.a_b, &before.j_b, &before.v_D})
      v->push_back(Vec3::Zero());
  }
  const double t_g = pipeline_.layout().graspTime(plan.z);
  return traj::SampledTrajectory::spliced(before, k, plan.minco, t_g);
}

scene::Condition movingCondition(const planner::Pipeline& pipeline, std::uint64_t seed,
                                 std::uint64_t index, double speed_m_s) {
  if (pipeline.scene().task != scene::TaskKind::kMoving)
    throw InputError("a moving condition needs the moving task's scene");
  scene::Condition c = pipeline.sampleCondition(seed, index);
  const double heading = std::atan2(c.task[1], c.task[0]);
  c.task << speed_m_s * std::cos(heading), speed_m_s * std::sin(heading);
  return c;
}

MovingFlight flyMoving(const Session& session, const scene::Condition& condition,
                       std::uint64_t seed, bool change, bool replan, sim::RunOptions options) {
  const planner::Pipeline& pipeline = session.pipeline();
  if (pipeline.scene().task != scene::TaskKind::kMoving)
    throw InputError("a moving flight needs the moving task's scene (--task moving), not the " +
                     std::string(enumName(pipeline.scene().task)) + " task's");
  if (const std::string why = pipeline.conditionProblem(condition); !why.empty())
    throw InputError("cannot fly this condition: " + why);
  const DeployedPlanner& deployed = session.deployed();
  const opt::Endpoints ends = pipeline.model().endpoints(condition);
  RecedingHorizon planner(pipeline, deployed.candidates(), deployed.settings(), ends.start_W,
                          ends.end_W, session.referenceRateHz(), replan);
  MovingFlight f;
  f.seed = seed;
  if (change) f.change = sim::MotionChange::draw(pipeline.scene().motion, seed);
  options.replanner = &planner;
  options.motion_change = f.change;
  options.observations = &f.observations;
  options.switches = &f.references;
  f.outcome = session.simulator().run(planner.hover(), condition.task, seed, options);
  f.records = planner.records();
  return f;
}

nlohmann::ordered_json movingJson(const MovingFlight& f, const scene::Condition& condition,
                                  std::uint64_t seed, bool replan) {
  using Json = nlohmann::ordered_json;
  const auto vec = [](const Vec3& p) { return Json::array({p.x(), p.y(), p.z()}); };
  Json plans = Json::array();
  for (const ReplanRecord& r : f.records)
    plans.push_back({{"t_s", r.t_s},
                     {"switch_s", r.switch_s},
                     {"solve_ms", r.solve_ms},
                     {"iterations", r.iterations},
                     {"first", r.first},
                     {"fallback", r.fallback},
                     {"result", r.result},
                     {"jump", {{"p_m", r.jump_p}, {"v_m_s", r.jump_v}, {"a_m_s2", r.jump_a}}},
                     {"grasp_point_W_m", vec(r.grasp_point_W)},
                     {"grasp_time_s", r.grasp_time_s}});
  return {{"format", "talon-moving"},
          {"condition", condition.vector()},
          {"speed_m_s", condition.task.head<2>().norm()},
          {"seed", seed},
          {"simulator_seed", f.seed},
          {"method", replan ? "replanned" : "open_loop"},
          {"change", f.change ? Json{{"at_s", f.change->at_s},
                                     {"speed_factor", f.change->speed_factor},
                                     {"turn_deg", rad2deg(f.change->turn_rad)}}
                              : Json(nullptr)},
          {"outcome", sim::outcomeJson(f.outcome, "(replanned in flight)", f.seed, "")},
          {"plans", plans}};
}

}  // namespace talon::deploy
