#include "talon/sim/simulator.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/robot/delta_arm.h"
#include "talon/sim/controller.h"
#include "talon/sim/mjcf.h"

namespace talon::sim {

const char* failureName(Failure f) {
  switch (f) {
    case Failure::kNone:
      return "none";
    case Failure::kNoContact:
      return "no_contact";
    case Failure::kKnockedOff:
      return "knocked_off";
    case Failure::kLostAfterPickup:
      return "lost_after_pickup";
    case Failure::kCrash:
      return "crash";
    case Failure::kDiverged:
      return "diverged";
  }
  return "?";
}

Reference Reference::fromMinco(const traj::MincoS3& minco, double grasp_time_s, double rate_hz) {
  Reference r;
  r.rate_hz = rate_hz;
  r.grasp_time_s = grasp_time_s;
  const double total = minco.totalDuration();
  const int n = static_cast<int>(std::floor(total * rate_hz + 1e-9)) + 1;
  for (int k = 0; k < n; ++k) {
    const double t = std::min(k / rate_hz, total);
    const Vec6 p = minco.position(t), v = minco.velocity(t), a = minco.acceleration(t),
               j = minco.jerk(t);
    r.p_b.push_back(p.head<3>());
    r.v_b.push_back(v.head<3>());
    r.a_b.push_back(a.head<3>());
    r.j_b.push_back(j.head<3>());
    r.p_D.push_back(p.tail<3>());
    r.v_D.push_back(v.tail<3>());
  }
  return r;
}

SceneSample SceneSample::draw(const SimSettings& s, std::uint64_t seed) {
  Rng rng = Rng::forStream(seed, 0x5CE7E);
  SceneSample out;
  out.object_mass_kg = rng.uniform(s.object_mass_min_kg, s.object_mass_max_kg);
  out.friction = rng.uniform(s.friction_min, s.friction_max);
  out.offset_m = Vec2(rng.uniform(-s.placement_offset_m, s.placement_offset_m),
                      rng.uniform(-s.placement_offset_m, s.placement_offset_m));
  return out;
}

namespace {
constexpr double kBuildHeight = 2.0;  // the model is compiled with the platform here, then moved

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

int id(const mjModel* m, int type, const char* name) {
  const int i = mj_name2id(m, type, name);
  TALON_DEMAND(i >= 0, std::string("MJCF has no ") + name);
  return i;
}

Mat3 quatToRotation(const double* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}
}  // namespace

Simulator::Simulator(const robot::RobotParams& robot, const scene::Scene& scene,
                     const SimSettings& settings)
    : robot_(robot), scene_(scene), settings_(settings) {
  settings_.validate();
  mjcf_ = buildMjcf(robot, scene, settings, Vec3(0.0, 0.0, kBuildHeight));
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "talon.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(mjcf_.size())) != 0)
    throw InputError("MuJoCo: cannot create the in-memory model file");
  const int f = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[f], mjcf_.data(), mjcf_.size());
  char error[1000] = "";
  model_ = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model_ == nullptr)
    throw InputError(std::string("MuJoCo rejected the generated model: ") + error);
}

Simulator::~Simulator() {
  if (model_ != nullptr) mj_deleteModel(model_);
}

Outcome Simulator::hover(const Vec3& p_W, double seconds, std::vector<LogRow>* log) const {
  Reference r;
  r.rate_hz = settings_.reference_rate_hz;
  const int n = static_cast<int>(seconds * r.rate_hz) + 1;
  for (int k = 0; k < n; ++k) {
    r.p_b.push_back(p_W);
    r.v_b.push_back(Vec3::Zero());
    r.a_b.push_back(Vec3::Zero());
    r.j_b.push_back(Vec3::Zero());
    r.p_D.push_back(robot_.delta.home_D_m);
    r.v_D.push_back(Vec3::Zero());
  }
  r.grasp_time_s = 1e9;  // never closes
  return run(r, 0, log);
}

Outcome Simulator::run(const Reference& ref, std::uint64_t seed, std::vector<LogRow>* log,
                       const StepObserver& observer) const {
  Outcome out;
  out.scene = SceneSample::draw(settings_, seed);
  if (ref.p_b.size() < 2) {
    out.failure = Failure::kDiverged;
    out.detail = "empty reference";
    return out;
  }
  // Per-run model copy with the scene randomization.
  std::unique_ptr<mjModel, ModelDeleter> m(mj_copyModel(nullptr, model_));
  const int obj_body = id(m.get(), mjOBJ_BODY, "object");
  const int obj_geom = id(m.get(), mjOBJ_GEOM, "object");
  const double mass_scale = out.scene.object_mass_kg / m->body_mass[obj_body];
  m->body_mass[obj_body] = out.scene.object_mass_kg;
  for (int k = 0; k < 3; ++k)
    m->body_inertia[3 * obj_body + k] *= mass_scale;
  m->geom_friction[3 * obj_geom] = out.scene.friction;
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));

  const int platform_body = id(m.get(), mjOBJ_BODY, "platform");
  const int plate_body = id(m.get(), mjOBJ_BODY, "plate");
  const int jp = m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, "platform")];
  const int jv = m->jnt_dofadr[id(m.get(), mjOBJ_JOINT, "platform")];
  const int jplate = m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, "plate")];
  const int jobj = m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, "object")];
  int shoulder_q[3], servo_act[3];
  for (int i = 0; i < 3; ++i) {
    shoulder_q[i] = m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, fmt::format("shoulder{}", i).c_str())];
    servo_act[i] = id(m.get(), mjOBJ_ACTUATOR, fmt::format("servo{}", i).c_str());
  }
  const int finger_act[2] = {id(m.get(), mjOBJ_ACTUATOR, "finger_l"),
                             id(m.get(), mjOBJ_ACTUATOR, "finger_r")};
  const int finger_geom[2] = {id(m.get(), mjOBJ_GEOM, "finger_l"),
                              id(m.get(), mjOBJ_GEOM, "finger_r")};
  const int finger_q[2] = {m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, "finger_l")],
                           m->jnt_qposadr[id(m.get(), mjOBJ_JOINT, "finger_r")]};

  // Initial state: platform level at the reference start, plate below it, object on the table.
  const Vec3 start = ref.p_b.front();
  const Vec3 shift = start - Vec3(0.0, 0.0, kBuildHeight);
  for (int k = 0; k < 3; ++k) {
    d->qpos[jp + k] += shift[k];
    d->qpos[jplate + k] += shift[k];
  }
  d->qpos[jobj + 0] += out.scene.offset_m.x();
  d->qpos[jobj + 1] += out.scene.offset_m.y();
  mj_forward(m.get(), d.get());
  const Vec3 object0(d->xpos[3 * obj_body], d->xpos[3 * obj_body + 1], d->xpos[3 * obj_body + 2]);

  const robot::DeltaArm arm(robot_.delta);
  const robot::FlatnessMap flat(robot_.platform.mass_kg, robot_.platform.gravity_m_s2);
  const double hover_thrust = robot_.platform.mass_kg * robot_.platform.gravity_m_s2;
  GeometricController controller(settings_.gains, robot_.platform.mass_kg,
                                 robot_.platform.inertia_diag_kg_m2, robot_.platform.gravity_m_s2);
  RotorModel rotors(robot_.rotors);
  rotors.setSteady(0.25 * hover_thrust);
  const double dt = m->opt.timestep;
  const double t_end = ref.duration() + settings_.hover_after_s;
  const double t_close = ref.grasp_time_s - settings_.gripper_lead_s;
  const double servo_step = robot_.delta.servo_speed_max_rad_s * dt;
  const int log_every =
      std::max(1, static_cast<int>(std::lround(1.0 / (settings_.reference_rate_hz * dt))));
  const double cos_crash = std::cos(deg2rad(settings_.crash_tilt_deg));
  Vec3 servo_target(d->qpos[shoulder_q[0]], d->qpos[shoulder_q[1]], d->qpos[shoulder_q[2]]);
  double err2_sum = 0.0;
  int err_count = 0;
  bool crashed = false, diverged = false, lifted = false, ever_contact = false;
  int steps = 0;

  for (double t_sim = 0.0;; ++steps) {
    const double t = t_sim - settings_.settle_s;  // trajectory time
    if (t > t_end) break;
    // Reference: linear interpolation between the 100 Hz samples (held before and after).
    const double s = std::clamp(t, 0.0, ref.duration()) * ref.rate_hz;
    const std::size_t k0 = std::min(static_cast<std::size_t>(s), ref.p_b.size() - 2);
    const double w = std::clamp(s - k0, 0.0, 1.0);
    auto lerp = [&](const std::vector<Vec3>& v) { return Vec3((1 - w) * v[k0] + w * v[k0 + 1]); };
    const bool moving = t >= 0.0 && t <= ref.duration();
    PlatformReference pr{lerp(ref.p_b), moving ? lerp(ref.v_b) : Vec3::Zero(),
                         moving ? lerp(ref.a_b) : Vec3::Zero(),
                         moving ? lerp(ref.j_b) : Vec3::Zero()};
    const Vec3 p_D_ref = lerp(ref.p_D);

    // Platform state and flight control.
    PlatformState ps;
    ps.p_W = Vec3(d->qpos[jp], d->qpos[jp + 1], d->qpos[jp + 2]);
    ps.R_WB = quatToRotation(d->qpos + jp + 3);
    ps.v_W = Vec3(d->qvel[jv], d->qvel[jv + 1], d->qvel[jv + 2]);
    ps.omega_B = Vec3(d->qvel[jv + 3], d->qvel[jv + 4], d->qvel[jv + 5]);
    const WrenchCommand cmd = controller.update(ps, pr, dt);
    const std::array<double, 4> thrust = rotors.step(rotors.allocate(cmd), dt);
    const WrenchCommand produced = rotors.wrench(thrust);
    const Vec3 force_W = ps.R_WB * Vec3(0.0, 0.0, produced.thrust_n);
    const Vec3 torque_W = ps.R_WB * produced.torque_B;
    for (int k = 0; k < 3; ++k) {
      d->xfrc_applied[6 * platform_body + k] = force_W[k];
      d->xfrc_applied[6 * platform_body + 3 + k] = torque_W[k];
    }
    out.peak_thrust_n = std::max(out.peak_thrust_n, produced.thrust_n);

    // Servos: IK of the reference, rate-limited targets.
    const robot::DeltaIkResult ik = arm.inverse(p_D_ref);
    if (ik.reachable) {
      for (int i = 0; i < 3; ++i) {
        const double goal =
            std::clamp(ik.joints_rad[i], robot_.delta.joint_min_rad, robot_.delta.joint_max_rad);
        servo_target[i] += std::clamp(goal - servo_target[i], -servo_step, servo_step);
      }
    }
    for (int i = 0; i < 3; ++i)
      d->ctrl[servo_act[i]] = servo_target[i];
    const bool close = t >= t_close;
    for (int f = 0; f < 2; ++f)
      d->ctrl[finger_act[f]] = close ? settings_.gripper_open_m : 0.0;

    mj_step(m.get(), d.get());
    t_sim += dt;

    // Health.
    bool finite = true;
    for (int k = 0; k < m->nq && finite; ++k)
      finite = std::isfinite(d->qpos[k]);
    for (int k = 0; k < m->nv && finite; ++k)
      finite = std::isfinite(d->qvel[k]);
    if (!finite || d->warning[mjWARN_BADQACC].number > 0 || ps.p_W.norm() > 100.0) {
      diverged = true;
      out.detail = !finite ? "non-finite state" : "unstable simulation";
      break;
    }
    if (ps.R_WB(2, 2) < cos_crash) {
      crashed = true;
      out.detail = "platform flipped";
    }

    // Contacts.
    bool finger_on[2] = {false, false};
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      if (con.dist > 1e-4) continue;
      const int g1 = con.geom1, g2 = con.geom2;
      const int b1 = m->geom_bodyid[g1], b2 = m->geom_bodyid[g2];
      for (int f = 0; f < 2; ++f)
        if ((g1 == finger_geom[f] && g2 == obj_geom) || (g2 == finger_geom[f] && g1 == obj_geom))
          finger_on[f] = true;
      if ((b1 == platform_body && b2 == 0) || (b2 == platform_body && b1 == 0)) {
        crashed = true;
        out.detail =
            fmt::format("platform hit the {}", mj_id2name(m.get(), mjOBJ_GEOM, b1 == 0 ? g1 : g2));
      }
    }
    const bool held = finger_on[0] && finger_on[1];
    // Once the gripper holds the object, the controller feeds forward its nominal mass.
    controller.setPayload(held && close ? scene_.object.mass_kg : 0.0);
    const Vec3 object(d->xpos[3 * obj_body], d->xpos[3 * obj_body + 1], d->xpos[3 * obj_body + 2]);
    const Vec3 plate(d->xpos[3 * plate_body], d->xpos[3 * plate_body + 1],
                     d->xpos[3 * plate_body + 2]);
    const double rise = object.z() - object0.z();
    out.object_lift_max_m = std::max(out.object_lift_max_m, rise);
    if (held && t >= ref.grasp_time_s - settings_.contact_window_before_s &&
        t <= ref.grasp_time_s + settings_.contact_window_after_s && !out.contact) {
      out.contact = true;
      out.touch_time_s = t;
      out.ee_offset_at_touch_m = (plate - object).head<2>().norm();
    }
    ever_contact = ever_contact || held;
    if (held && out.contact && rise > settings_.lift_height_m) lifted = true;

    // The planned end-effector position (at the reference's attitude), for tracking and logs.
    const bool logging = steps % log_every == 0;
    Vec3 ee_plan = Vec3::Zero();
    if (moving || (logging && log != nullptr))
      ee_plan = flat.forward(pr.a_W, pr.j_W).R_WB * (robot_.platform.p_B_D_m + p_D_ref) + pr.p_W;
    // Tracking over the trajectory.
    if (moving) {
      const double e = (ps.p_W - pr.p_W).norm();
      err2_sum += e * e;
      ++err_count;
      out.tracking_max_m = std::max(out.tracking_max_m, e);
      out.ee_tracking_max_m = std::max(out.ee_tracking_max_m, (plate - ee_plan).norm());
    }
    if (logging) {
      if (log != nullptr) {
        LogRow row;
        row.t = t;
        row.p_ref = pr.p_W;
        row.p = ps.p_W;
        row.ee_ref_W = ee_plan;
        row.ee_W = plate;
        row.object_W = object;
        for (int i = 0; i < 3; ++i)
          row.joints[i] = d->qpos[shoulder_q[i]];
        row.R_WB = ps.R_WB;
        row.tilt_deg = rad2deg(std::acos(std::clamp(ps.R_WB(2, 2), -1.0, 1.0)));
        row.thrust_n = produced.thrust_n;
        row.gripper = 0.5 * (d->qpos[finger_q[0]] + d->qpos[finger_q[1]]);
        row.finger_contacts = finger_on[0] + finger_on[1];
        log->push_back(row);
      }
      if (observer) observer(m.get(), d.get(), t);
    }
    if (crashed) break;
  }
  out.simulated_s = steps * dt;
  out.tracking_rms_m = err_count > 0 ? std::sqrt(err2_sum / err_count) : 0.0;

  // Labels at the end of the run.
  bool held_end = false;
  for (int c = 0; c < d->ncon && !diverged; ++c) {
    const mjContact& con = d->contact[c];
    if (con.dist > 1e-4) continue;
    for (int f = 0; f < 2; ++f)
      if ((con.geom1 == finger_geom[f] && con.geom2 == obj_geom) ||
          (con.geom2 == finger_geom[f] && con.geom1 == obj_geom))
        held_end = true;
  }
  const Vec3 object_end(d->xpos[3 * obj_body], d->xpos[3 * obj_body + 1],
                        d->xpos[3 * obj_body + 2]);
  out.lift = out.contact && lifted;
  out.complete = out.lift && held_end && object_end.z() - object0.z() > settings_.lift_height_m &&
                 !crashed && !diverged;
  const double displaced = (object_end - object0).norm();
  if (diverged)
    out.failure = Failure::kDiverged;
  else if (crashed)
    out.failure = Failure::kCrash;
  else if (out.complete)
    out.failure = Failure::kNone;
  else if (out.lift)
    out.failure = Failure::kLostAfterPickup;
  else if (displaced > 0.02 || ever_contact || out.contact)
    out.failure = Failure::kKnockedOff;
  else
    out.failure = Failure::kNoContact;
  if (out.detail.empty() && out.failure == Failure::kKnockedOff)
    out.detail = fmt::format("object moved {:.3f} m", displaced);
  return out;
}

}  // namespace talon::sim
