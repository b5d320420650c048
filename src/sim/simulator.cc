#include "talon/sim/simulator.h"

#include <fmt/format.h>
#include <mujoco/mujoco.h>
#include <cstdio>
#include <mutex>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>

#include "talon/core/error.h"
#include "talon/core/rng.h"
#include "talon/robot/delta_arm.h"
#include "talon/sim/controller.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/report.h"

namespace talon::sim {

const char* failureName(Failure f) {
  return enumName(f);
}

SceneSample SceneSample::draw(const SimSettings& s, std::uint64_t seed) {
  Rng rng = Rng::forStream(seed, 0x5CE7E);
  SceneSample out;
  out.object_mass_kg = rng.uniform(s.object_mass_min_kg, s.object_mass_max_kg);
  out.friction = rng.uniform(s.friction_min, s.friction_max);
  const PerceptionError e = perceptionError(s.perception);
  out.perception = s.perception;
  out.offset_m = Vec2(rng.uniform(-e.offset_m, e.offset_m), rng.uniform(-e.offset_m, e.offset_m));
  out.yaw_rad = deg2rad(rng.uniform(-e.yaw_deg, e.yaw_deg));
  out.width_m = rng.uniform(s.object_width_min_m, s.object_width_max_m);
  return out;
}

MotionChange MotionChange::draw(const scene::MotionSpec& spec, std::uint64_t seed) {
  Rng rng = Rng::forStream(seed, 0xC4A7);
  MotionChange c;
  c.at_s = rng.uniform(spec.change_after_min_s, spec.change_after_max_s);
  c.speed_factor = 1.0 + rng.uniform(-spec.change_speed_fraction, spec.change_speed_fraction);
  c.turn_rad = deg2rad(rng.uniform(-spec.change_heading_deg, spec.change_heading_deg));
  return c;
}

Vec3 cartVelocity(const scene::MotionSpec& spec, const Vec3& v0_W,
                  const std::optional<MotionChange>& change, double t_s) {
  if (!change || t_s <= change->at_s) return v0_W;
  const Vec3 v1 =
      change->speed_factor * (Eigen::AngleAxisd(change->turn_rad, Vec3::UnitZ()) * v0_W);
  const double gap = (v1 - v0_W).norm();
  if (gap < 1e-12) return v1;
  const double f = std::min(1.0, (t_s - change->at_s) * spec.cart_accel_max_m_s2 / gap);
  return v0_W + f * (v1 - v0_W);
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

bool ModelIds::isScenery(int body) const {
  return body == 0 || body == task_body || (cart_body >= 0 && body == cart_body) ||
         std::find(scenery_bodies.begin(), scenery_bodies.end(), body) != scenery_bodies.end();
}

ModelIds ModelIds::resolve(const mjModel* m, const std::string& object) {
  ModelIds ids;
  if (mj_name2id(m, mjOBJ_BODY, object.c_str()) >= 0) {
    ids.object_body = id(m, mjOBJ_BODY, object.c_str());
    ids.object_geom = id(m, mjOBJ_GEOM, object.c_str());
    ids.object_q = m->jnt_qposadr[id(m, mjOBJ_JOINT, object.c_str())];
    ids.object_v = m->jnt_dofadr[id(m, mjOBJ_JOINT, object.c_str())];
  }
  const std::string prefix = kMissionObjectPrefix;
  for (int b = 1; b < m->nbody; ++b) {
    const char* name = mj_id2name(m, mjOBJ_BODY, b);
    if (name != nullptr && b != ids.object_body && std::string(name).rfind(prefix, 0) == 0)
      ids.scenery_bodies.push_back(b);
  }
  for (const char* posed : {"gate", "basket"})
    if (mj_name2id(m, mjOBJ_BODY, posed) >= 0) {
      ids.task_body = id(m, mjOBJ_BODY, posed);
      ids.task_mocap = m->body_mocapid[ids.task_body];
      TALON_DEMAND(ids.task_mocap >= 0, std::string("MJCF's ") + posed + " is not a mocap body");
    }
  if (mj_name2id(m, mjOBJ_BODY, "cart") >= 0) {
    ids.cart_body = id(m, mjOBJ_BODY, "cart");
    const char* axes[2] = {"cart_x", "cart_y"};
    for (int k = 0; k < 2; ++k) {
      const int j = id(m, mjOBJ_JOINT, axes[k]);
      ids.cart_q[k] = m->jnt_qposadr[j];
      ids.cart_v[k] = m->jnt_dofadr[j];
      ids.cart_act[k] = id(m, mjOBJ_ACTUATOR, axes[k]);
    }
  }
  ids.platform_body = id(m, mjOBJ_BODY, "platform");
  ids.plate_body = id(m, mjOBJ_BODY, "plate");
  ids.platform_q = m->jnt_qposadr[id(m, mjOBJ_JOINT, "platform")];
  ids.platform_v = m->jnt_dofadr[id(m, mjOBJ_JOINT, "platform")];
  ids.plate_q = m->jnt_qposadr[id(m, mjOBJ_JOINT, "plate")];
  for (int i = 0; i < 3; ++i) {
    ids.shoulder_q[i] = m->jnt_qposadr[id(m, mjOBJ_JOINT, fmt::format("shoulder{}", i).c_str())];
    ids.servo_act[i] = id(m, mjOBJ_ACTUATOR, fmt::format("servo{}", i).c_str());
  }
  const char* fingers[2] = {"finger_l", "finger_r"};
  for (int f = 0; f < 2; ++f) {
    ids.finger_act[f] = id(m, mjOBJ_ACTUATOR, fingers[f]);
    ids.finger_geom[f] = id(m, mjOBJ_GEOM, fingers[f]);
    ids.finger_q[f] = m->jnt_qposadr[id(m, mjOBJ_JOINT, fingers[f])];
  }
  return ids;
}

namespace {
// MuJoCo's default warning handler prints to stdout, into a command's result (`--quiet` and
// all), and appends to MUJOCO_LOG.TXT in the user's working folder. Talon's handler writes one
// line to stderr only; the rollout reports the consequence (e.g. failure "diverged").
void warnOnStderr(const char* message) {
  std::fprintf(stderr, "talon: MuJoCo warning: %s\n", message);
}

// MuJoCo 2.2.2's box-box collider can return a phantom deep contact for boxes resting face to
// face (google-deepmind/mujoco#3476): a point outside both boxes at a depth of about a box's
// width, which the solver resolves by launching the resting box at metres per second (seen in
// Collect the Boxes: a box at rest on the crate's floor shot 5 m up, nothing near it). The
// boxes here are the tables, the objects and the robot's pads and links; their real contacts
// lie on both boxes. This collider keeps the engine's contacts whose point lies inside both
// boxes (within kPhantomToleranceM, and the distance of one sensed within a margin) and drops
// the rest.
constexpr double kPhantomToleranceM = 0.005;
mjfCollision engine_box_box = nullptr;

bool insideBox(const mjModel* m, const mjData* d, int g, const mjtNum* p, double tolerance) {
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->geom_xmat + 9 * g);
  const Vec3 local =
      R.transpose() * (Vec3(p[0], p[1], p[2]) -
                       Vec3(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]));
  for (int k = 0; k < 3; ++k)
    if (std::abs(local[k]) > m->geom_size[3 * g + k] + tolerance) return false;
  return true;
}

int boxBoxWithoutPhantoms(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2,
                          mjtNum margin) {
  const int n = engine_box_box(m, d, con, g1, g2, margin);
  int kept = 0;
  for (int k = 0; k < n; ++k) {
    // A contact sensed within a margin (the gate's bars) lies between the surfaces.
    const double tolerance = kPhantomToleranceM + std::max(0.0, static_cast<double>(con[k].dist));
    if (insideBox(m, d, g1, con[k].pos, tolerance) && insideBox(m, d, g2, con[k].pos, tolerance))
      con[kept++] = con[k];
  }
  return kept;
}

// The compiled model of @p mjcf (InputError with MuJoCo's message when it does not compile).
mjModel* compileModel(const std::string& mjcf) {
  static std::once_flag handler;
  std::call_once(handler, [] {
    mju_user_warning = warnOnStderr;
    engine_box_box = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = boxBoxWithoutPhantoms;
  });
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "talon.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(mjcf.size())) != 0)
    throw InputError("MuJoCo: cannot create the in-memory model file");
  const int f = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[f], mjcf.data(), mjcf.size());
  char error[1000] = "";
  mjModel* model = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (model == nullptr)
    throw InputError(std::string("MuJoCo rejected the generated model: ") + error);
  return model;
}
}  // namespace

Simulator::Simulator(const robot::RobotParams& robot, const scene::Scene& scene,
                     const SimSettings& settings)
    : robot_(robot), scene_(scene), settings_(settings) {
  settings_.validate();
  mjcf_ = buildMjcf(robot, scene, settings, Vec3(0.0, 0.0, kBuildHeight));
  model_ = compileModel(mjcf_);
  ids_ = std::make_unique<ModelIds>(ModelIds::resolve(model_));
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
  RunOptions options;
  options.log = log;
  return run(r, 0, options);
}

// ---------------------------------------------------------------------------------------------
// One rollout, in named phases: prepare (randomized model copy, initial state), then per step
// control -> physics -> health -> contacts -> labels -> tracking/log; the phase of the
// trajectory (settle before t = 0, track over the trajectory, hold after it) decides what the
// controller tracks. finish() turns what was seen into the outcome labels.
namespace {

/// What touches what at one instant (the one contact rule of the simulator): the fingers may
/// touch the object; any other robot contact, with the object or the scene, is a collision (a
/// contact with the gate's bars is the gate's own).
struct Contacts {
  bool finger_on[2] = {false, false};  ///< each finger pad touching the object
  std::string pad_hit;                 ///< "<pad> hit the <geom>": a pad on the scene ("" = none)
  std::string robot_hit;               ///< "<robot body> hit the <geom>" ("" = none)
  std::string robot_on_object;         ///< "<robot body> hit the object": not a pad ("" = none)
  std::string task_hit;                ///< "<robot body> hit the <gate or basket geom>" ("" = none)
  double gate_distance_m = kGateSensingM;  ///< closest robot part to a bar (within sensing)
  bool object_on_scene = false;       ///< the object touches a table, an obstacle or the ground
  double object_table_force_n = 0.0;  ///< normal force between object and scene [N]
  /// Both fingers on the object: the object is held.
  bool held() const { return finger_on[0] && finger_on[1]; }
};

std::string geomName(const mjModel* m, int g) {
  const char* name = mj_id2name(m, mjOBJ_GEOM, g);
  return name != nullptr ? name : mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[g]);
}

Contacts contactsOf(const mjModel* m, const mjData* d, const ModelIds& ids) {
  Contacts c;
  for (int k = 0; k < d->ncon; ++k) {
    const mjContact& con = d->contact[k];
    if (con.dist > 1e-4) {  // only the gate's bars sense beyond contact
      const bool gate1 = m->geom_bodyid[con.geom1] == ids.task_body,
                 gate2 = m->geom_bodyid[con.geom2] == ids.task_body;
      if (gate1 != gate2) c.gate_distance_m = std::min(c.gate_distance_m, con.dist);
      continue;
    }
    int g1 = con.geom1, g2 = con.geom2;
    int b1 = m->geom_bodyid[g1], b2 = m->geom_bodyid[g2];
    // The gate's mocap body is part of the scene (welded to the world for the rollout), and so
    // are a mission's other objects.
    const bool world1 = ids.isScenery(b1), world2 = ids.isScenery(b2);
    const bool object1 = b1 == ids.object_body, object2 = b2 == ids.object_body;
    if ((world1 || object1) && !(world2 || object2)) {  // robot geom first
      std::swap(g1, g2);
      std::swap(b1, b2);
    }
    const bool robot1 = !(ids.isScenery(b1) || b1 == ids.object_body);  // swapped
    const bool other_object = m->geom_bodyid[g2] == ids.object_body;
    if (robot1 && b2 == ids.task_body) {
      c.gate_distance_m = 0.0;
      if (c.task_hit.empty())
        c.task_hit = fmt::format("{} hit the {}", mj_id2name(m, mjOBJ_BODY, b1), geomName(m, g2));
    } else if (robot1) {
      const bool finger = g1 == ids.finger_geom[0] || g1 == ids.finger_geom[1];
      if (finger && other_object) {
        c.finger_on[g1 == ids.finger_geom[0] ? 0 : 1] = true;
      } else if (finger) {
        if (c.pad_hit.empty())
          c.pad_hit = fmt::format("{} hit the {}", geomName(m, g1), geomName(m, g2));
      } else if (other_object) {
        if (c.robot_on_object.empty())
          c.robot_on_object = fmt::format("{} hit the object", mj_id2name(m, mjOBJ_BODY, b1));
      } else if (c.robot_hit.empty()) {
        c.robot_hit = fmt::format("{} hit the {}", mj_id2name(m, mjOBJ_BODY, b1), geomName(m, g2));
      }
    } else if (world1 != world2) {  // the object on the scene
      c.object_on_scene = true;
      mjtNum force[6];
      mj_contactForce(m, d, k, force);
      c.object_table_force_n += std::abs(force[0]);
    }
  }
  return c;
}

Vec3 bodyPosition(const mjData* d, int body) {
  return Vec3(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
}

// The grasp point of the gripper: the plate's origin plus its orientation times the tool offset.
Vec3 toolPosition(const mjData* d, int plate_body, const Vec3& tool_D) {
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * plate_body);
  return bodyPosition(d, plate_body) + R * tool_D;
}

// A free body's joint at @p p_W, upright, turned by @p yaw_rad about the vertical.
void poseFreeBody(mjData* d, int q, const Vec3& p_W, double yaw_rad) {
  for (int k = 0; k < 3; ++k)
    d->qpos[q + k] = p_W[k];
  d->qpos[q + 3] = std::cos(0.5 * yaw_rad);
  d->qpos[q + 4] = d->qpos[q + 5] = 0.0;
  d->qpos[q + 6] = std::sin(0.5 * yaw_rad);
}

}  // namespace

/// The physical state one flight advances: the MuJoCo model and data, the controller's and the
/// rotors' state, the servo and gripper targets and the simulated time. A single rollout makes
/// and flies its own; a mission's legs fly one in turn (MissionFlight), each leg a rollout of
/// its own reference and labels on the state the last one left.
struct Flight {
  Flight(const robot::RobotParams& robot, const SimSettings& settings)
      : controller(settings.gains, robot.platform.mass_kg, robot.platform.inertia_diag_kg_m2,
                   robot.platform.gravity_m_s2),
        rotors(robot.rotors) {}
  std::unique_ptr<mjModel, ModelDeleter> m;  ///< null until the first rollout makes it
  std::unique_ptr<mjData, DataDeleter> d;
  GeometricController controller;
  RotorModel rotors;
  Vec3 servo_target = Vec3::Zero();  ///< the servos' rate-limited targets [rad]
  double pad_target = 0.0;           ///< the fingers' rate-limited target [m]
  bool closing = false;              ///< the gripper is told to close
  bool started = false;              ///< a rollout has flown (the settle phase is behind)
  double t_sim = 0.0;                ///< simulated time since the start [s]
};

namespace {

enum class Phase { kSettle, kTrack, kHold };

class Rollout {
 public:
  /// A rollout of @p ref on @p flight: a single one (the flight has no model yet: it copies
  /// @p base with the randomization @p sample) or a leg of a mission (MissionFlight; the flight
  /// goes on from where the last leg left it). @p last: the flight ends with this rollout (the
  /// hover after the reference).
  Rollout(Flight& flight, const mjModel* base, const ModelIds& ids, const robot::RobotParams& robot,
          const scene::Scene& scene, const SimSettings& settings, const Reference& ref,
          const VecX& task_entries, const SceneSample& sample, bool last,
          const RunOptions& options = {})
      : ids_(ids),
        robot_(robot),
        scene_(scene),
        settings_(settings),
        ref_(ref),
        arm_(robot.delta),
        flat_(robot.platform.mass_kg, robot.platform.gravity_m_s2),
        f_(flight),
        options_(options),
        fresh_(flight.m == nullptr),
        first_(!flight.started),
        last_(last),
        place_(scene.task == scene::TaskKind::kPlace),
        moving_(scene.task == scene::TaskKind::kMoving) {
    out_.task = scene.task;
    out_.scene = sample;
    if (moving_) v0_W_ = Vec3(task_entries[0], task_entries[1], 0.0);
    if (scene.task == scene::TaskKind::kGate)
      gate_ = scene::gatePose(scene.gate, task_entries[0], task_entries[1]);
    if (scene.task == scene::TaskKind::kThrow) {
      basket_ = scene::basketPose(scene.basket, task_entries[0], task_entries[1]);
      // The ball is the scene's own, not randomized.
      out_.scene.object_mass_kg = scene.basket.ball_mass_kg;
      out_.scene.friction = scene.basket.ball_friction;
      out_.scene.offset_m = Vec2::Zero();
      out_.scene.yaw_rad = 0.0;
      out_.scene.width_m = 2.0 * scene.basket.ball_radius_m;
    }
    if (place_ && fresh_) {
      // The box starts in the gripper: no pose on a table to randomize.
      out_.scene.offset_m = Vec2::Zero();
      out_.scene.yaw_rad = 0.0;
    }
    prepare(base);
  }

  /// The moving task's per-sample observation noise (its own stream of the seed).
  void observeWith(Rng rng) { observation_rng_ = rng; }

  /// Runs to the end (or to a crash or divergence) and labels the outcome.
  Outcome run(std::vector<LogRow>* log, const StepObserver& observer) {
    // The throw flies on until its retention is judged, the place until placed is (a replanned
    // reference may change the end).
    const auto endOfRun = [&] {
      return std::max(ref_.duration() + (last_ ? settings_.hover_after_s : 0.0),
                      releases() ? ref_.grasp_time_s + judgedAfterS() + dt_ : 0.0);
    };
    double t_end = endOfRun();
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(settings_.max_wall_s));
    for (;; ++steps_) {
      const double t = f_.t_sim - start_s_;  // trajectory time
      if (t > t_end) break;
      if (steps_ % 256 == 0 && std::chrono::steady_clock::now() > deadline) {
        timed_out_ = true;
        out_.detail =
            fmt::format("wall-time budget {} s ran out at t = {:.2f} s", settings_.max_wall_s, t);
        break;
      }
      const Phase phase = t < 0.0                ? Phase::kSettle
                          : t <= ref_.duration() ? Phase::kTrack
                                                 : Phase::kHold;
      const Step step = control(t, phase);
      mj_step(f_.m.get(), f_.d.get());
      f_.t_sim += dt_;
      if (!healthy(step.platform.p_W)) break;
      if (step.platform.R_WB(2, 2) < cos_crash_) {
        crashed_ = true;
        out_.detail = "platform flipped";
      }
      const Contacts contacts = observeContacts(t);
      record(t, phase, step, contacts, log, observer);
      if (moving_ && observeObject(t + dt_)) t_end = endOfRun();
      if (crashed_ || collided_ || task_hit_) break;
      if (options_.stop_when_decided && decided(t, contacts)) {
        out_.stopped_early = true;
        break;
      }
    }
    f_.started = true;
    return finish();
  }

 private:
  struct Step {
    PlatformState platform;
    PlatformReference reference;
    Vec3 p_D_ref = Vec3::Zero();
    double thrust_n = 0.0;
  };

  // A single rollout's model copy with the scene randomization; the platform at the reference
  // start (the flight's first rollout); the task's pose; the labels' starting state.
  void prepare(const mjModel* base) {
    const bool object = scene_.hasObject();
    if (fresh_) {
      f_.m.reset(mj_copyModel(nullptr, base));
      if (object) {
        const double mass_scale = out_.scene.object_mass_kg / f_.m->body_mass[ids_.object_body];
        f_.m->body_mass[ids_.object_body] = out_.scene.object_mass_kg;
        for (int k = 0; k < 3; ++k)
          f_.m->body_inertia[3 * ids_.object_body + k] *= mass_scale;
        f_.m->geom_friction[3 * ids_.object_geom] = out_.scene.friction;
        f_.m->geom_size[3 * ids_.object_geom] = f_.m->geom_size[3 * ids_.object_geom + 1] =
            0.5 * out_.scene.width_m;
      }
      f_.d.reset(mj_makeData(f_.m.get()));
      if (object)
        poseFreeBody(f_.d.get(), ids_.object_q,
                     Eigen::Map<const Vec3>(f_.d->qpos + ids_.object_q) +
                         Vec3(out_.scene.offset_m.x(), out_.scene.offset_m.y(), 0.0),
                     out_.scene.yaw_rad);
      if (moving_) startCart();
    }
    if (first_) {
      const Vec3 shift = ref_.p_b.front() - Vec3(0.0, 0.0, kBuildHeight);
      for (int k = 0; k < 3; ++k) {
        f_.d->qpos[ids_.platform_q + k] += shift[k];
        f_.d->qpos[ids_.plate_q + k] += shift[k];
      }
    }
    if (gate_ || basket_) {
      const Eigen::Quaterniond q(gate_ ? gate_->R_WG : Mat3::Identity());
      const Vec3 centre = gate_ ? gate_->center_W_m : basket_->center_W_m;
      for (int k = 0; k < 3; ++k)
        f_.d->mocap_pos[3 * ids_.task_mocap + k] = centre[k];
      f_.d->mocap_quat[4 * ids_.task_mocap + 0] = q.w();
      f_.d->mocap_quat[4 * ids_.task_mocap + 1] = q.x();
      f_.d->mocap_quat[4 * ids_.task_mocap + 2] = q.y();
      f_.d->mocap_quat[4 * ids_.task_mocap + 3] = q.z();
    }
    mj_forward(f_.m.get(), f_.d.get());
    // A leg's payload is where the grasp leg left it; a single rollout's starts in the gripper.
    if (releases() && fresh_) holdObject();
    if (object) object0_ = bodyPosition(f_.d.get(), ids_.object_body);
    if (moving_) cart0_ = bodyPosition(f_.d.get(), ids_.cart_body);
    dt_ = f_.m->opt.timestep;
    start_s_ = f_.t_sim + (first_ ? settings_.settle_s : 0.0);
    // The gripper closes before t_g to grasp; it opens at t_g to throw or place; it stays open
    // else.
    t_close_ = closingTime();
    if (releases() && fresh_) f_.pad_target = robot_.gripper.open_m;  // closed on it already
    servo_step_ = robot_.delta.servo_speed_max_rad_s * dt_;
    pad_step_ = settings_.gripperPadSpeed() * dt_;
    log_every_ =
        std::max(1, static_cast<int>(std::lround(1.0 / (settings_.reference_rate_hz * dt_))));
    cos_crash_ = std::cos(deg2rad(settings_.crash_tilt_deg));
    if (first_) {
      f_.rotors.setSteady(0.25 * robot_.platform.mass_kg * robot_.platform.gravity_m_s2);
      for (int i = 0; i < 3; ++i)
        f_.servo_target[i] = f_.d->qpos[ids_.shoulder_q[i]];
    }
    reach_ = reach();
    object_last_ = object0_;
    if (gate_) side_ = gate_->normal().dot(ref_.p_b.front() - gate_->center_W_m);
  }

  // When the gripper starts closing before t_g to grasp (never for the throw, the place and a
  // task without an object) [s].
  double closingTime() const {
    return scene_.hasObject() && !place_
               ? ref_.grasp_time_s -
                     settings_.gripperLeadS(robot_.gripper.open_m, scene_.object.size_m.y())
               : std::numeric_limits<double>::infinity();
  }

  // Every robot part lies within this of the platform centre: the rotors (collision radius) or
  // the arm down to the plate, fingers and rods (tool offset + kBelowPlateM) [m].
  double reach() const {
    double arm = 0.0;
    for (const Vec3& p_D : ref_.p_D)
      arm = std::max(arm, (robot_.platform.p_B_D_m + p_D).norm());
    return std::max(robot_.platform.collision_radius_m, arm + kBelowPlateM);
  }

  // The moving task: the cart and the object on it already travel at the condition's velocity
  // when the settle phase begins, from where they reach the scene's pose (the placement offset
  // included) at t = 0.
  void startCart() {
    const double lead = first_ ? settings_.settle_s : 0.0;
    const Vec3 back = -lead * v0_W_;
    for (int k = 0; k < 2; ++k) {
      f_.d->qpos[ids_.cart_q[k]] = out_.scene.offset_m[k] + back[k];
      f_.d->qvel[ids_.cart_v[k]] = v0_W_[k];
      f_.d->qpos[ids_.object_q + k] += back[k];
      f_.d->qvel[ids_.object_v + k] = v0_W_[k];
    }
    next_observation_s_ = -lead;
  }

  // The moving task after a physics step that ended at trajectory time @p t: an observation
  // when one is due (the object's centre, less the profile's fixed error, plus the per-sample
  // noise) and, with a replanner, its verdict. Returns true when the reference changed.
  bool observeObject(double t) {
    if (t + 1e-9 < next_observation_s_) return false;
    next_observation_s_ += 1.0 / scene_.motion.observation_rate_hz;
    const double noise = scene_.motion.observation_noise_m;
    const Vec3 error(out_.scene.offset_m.x(), out_.scene.offset_m.y(), 0.0);
    Vec3 jitter;
    for (int k = 0; k < 3; ++k)
      jitter[k] = observation_rng_.uniform(-noise, noise);
    observations_.push_back({t, bodyPosition(f_.d.get(), ids_.object_body) - error + jitter});
    if (options_.observations != nullptr) options_.observations->push_back(observations_.back());
    if (options_.replanner == nullptr) return false;
    std::optional<Reference> next = options_.replanner->update(t, observations_, ref_);
    if (!next) return false;
    if (const std::string bad = referenceProblem(*next, settings_); !bad.empty())
      throw InternalError("the replanner handed a reference that cannot be flown: " + bad);
    ref_ = std::move(*next);
    if (!f_.closing) t_close_ = closingTime();
    reach_ = reach();
    if (options_.switches != nullptr) options_.switches->emplace_back(t, ref_);
    return true;
  }

  // Flight control, servos and gripper for trajectory time t.
  Step control(double t, Phase phase) {
    Step s;
    // Reference: linear interpolation between the samples (held before and after).
    auto lerp = [&](const std::vector<Vec3>& v) { return ref_.at(v, t); };
    const bool moving = phase == Phase::kTrack;
    s.reference = {lerp(ref_.p_b), moving ? lerp(ref_.v_b) : Vec3::Zero(),
                   moving ? lerp(ref_.a_b) : Vec3::Zero(), moving ? lerp(ref_.j_b) : Vec3::Zero()};
    s.p_D_ref = lerp(ref_.p_D);

    s.platform = platform();
    const WrenchCommand cmd = f_.controller.update(s.platform, s.reference, dt_);
    const std::array<double, 4> thrust = f_.rotors.step(f_.rotors.allocate(cmd), dt_);
    const WrenchCommand produced = f_.rotors.wrench(thrust);
    const Vec3 force_W = s.platform.R_WB * Vec3(0.0, 0.0, produced.thrust_n);
    const Vec3 torque_W = s.platform.R_WB * produced.torque_B;
    for (int k = 0; k < 3; ++k) {
      f_.d->xfrc_applied[6 * ids_.platform_body + k] = force_W[k];
      f_.d->xfrc_applied[6 * ids_.platform_body + 3 + k] = torque_W[k];
    }
    s.thrust_n = produced.thrust_n;
    out_.peak_thrust_n = std::max(out_.peak_thrust_n, produced.thrust_n);

    // Servos: IK of the reference, rate-limited targets.
    const robot::DeltaIkResult ik = arm_.inverse(s.p_D_ref);
    if (ik.reachable)
      for (int i = 0; i < 3; ++i) {
        const double goal =
            std::clamp(ik.joints_rad[i], robot_.delta.joint_min_rad, robot_.delta.joint_max_rad);
        f_.servo_target[i] += std::clamp(goal - f_.servo_target[i], -servo_step_, servo_step_);
      }
    for (int i = 0; i < 3; ++i)
      f_.d->ctrl[ids_.servo_act[i]] = f_.servo_target[i];
    const bool was_closing = f_.closing;
    f_.closing = releases() ? t < ref_.grasp_time_s : t >= t_close_;
    // A servo told to open leaves from where the pads are (on the payload), not from the closed
    // goal it was stalled short of.
    if (was_closing && !f_.closing)
      f_.pad_target = 0.5 * (f_.d->qpos[ids_.finger_q[0]] + f_.d->qpos[ids_.finger_q[1]]);
    // The pads' target moves at the servo's speed (the position loop then follows it).
    const double pad_goal = f_.closing ? robot_.gripper.open_m : 0.0;
    f_.pad_target += std::clamp(pad_goal - f_.pad_target, -pad_step_, pad_step_);
    for (int f = 0; f < 2; ++f)
      f_.d->ctrl[ids_.finger_act[f]] = f_.pad_target;
    if (moving_) {
      const Vec3 v = cartVelocity(scene_.motion, v0_W_, options_.motion_change, t);
      for (int k = 0; k < 2; ++k)
        f_.d->ctrl[ids_.cart_act[k]] = v[k];
    }
    return s;
  }

  // The platform's measured state.
  PlatformState platform() const {
    const int jp = ids_.platform_q, jv = ids_.platform_v;
    PlatformState p;
    p.p_W = Vec3(f_.d->qpos[jp], f_.d->qpos[jp + 1], f_.d->qpos[jp + 2]);
    p.R_WB = quatToRotation(f_.d->qpos + jp + 3);
    p.v_W = Vec3(f_.d->qvel[jv], f_.d->qvel[jv + 1], f_.d->qvel[jv + 2]);
    p.omega_B = Vec3(f_.d->qvel[jv + 3], f_.d->qvel[jv + 4], f_.d->qvel[jv + 5]);
    return p;
  }

  // The measured end-effector (grasp) point.
  Vec3 tool() const { return toolPosition(f_.d.get(), ids_.plate_body, arm_.tool()); }

  // Divergence: non-finite state, MuJoCo's bad-acceleration warning or a runaway platform
  // (@p p_W: its position before the step).
  bool healthy(const Vec3& p_W) {
    bool finite = true;
    for (int k = 0; k < f_.m->nq && finite; ++k)
      finite = std::isfinite(f_.d->qpos[k]);
    for (int k = 0; k < f_.m->nv && finite; ++k)
      finite = std::isfinite(f_.d->qvel[k]);
    if (finite && f_.d->warning[mjWARN_BADQACC].number == 0 && p_W.norm() <= kRunawayRadiusM)
      return true;
    diverged_ = true;
    out_.detail = !finite ? "non-finite state" : "unstable simulation";
    return false;
  }

  // Contacts, the payload feed-forward and the contact and lift labels.
  Contacts observeContacts(double t) {
    const Contacts c = contactsOf(f_.m.get(), f_.d.get(), ids_);
    if (!c.robot_hit.empty() && !collided_) {
      collided_ = true;
      if (!pad_hit_) out_.detail = c.robot_hit;
    }
    if (!c.pad_hit.empty() && !pad_hit_) {
      pad_hit_ = true;
      if (!collided_) out_.detail = c.pad_hit;
    }
    if (!c.task_hit.empty() && !task_hit_) {
      task_hit_ = true;
      if (!collided_ && !pad_hit_) out_.detail = c.task_hit;
    }
    if (releases()) {
      observeRelease(t, c);
      return c;
    }
    // Any robot part but the pads on the grasp's object is a collision.
    if (!c.robot_on_object.empty() && !collided_) {
      collided_ = true;
      if (!pad_hit_) out_.detail = c.robot_on_object;
    }
    if (gate_) {
      out_.gate_clearance_m = std::min(out_.gate_clearance_m, c.gate_distance_m);
      observeCrossing(t);
      return c;
    }
    // Pressing counts while the gripper holds the object (a dropped box's impact does not), as
    // a force sustained over the filter time (single-step contact-solver spikes do not).
    const double alpha = dt_ / (settings_.table_force_filter_s + dt_);
    pressing_n_ = c.held() ? pressing_n_ + alpha * (c.object_table_force_n - pressing_n_) : 0.0;
    out_.table_force_max_n = std::max(out_.table_force_max_n, pressing_n_);
    if (pressing_n_ > settings_.table_force_limit_n && !pressed_) {
      pressed_ = true;
      if (out_.detail.empty())
        out_.detail = fmt::format("object pressed into the table with {:.1f} N", pressing_n_);
    }
    const bool held = c.held();
    // Once the gripper holds the object, the controller feeds forward its mass (this rollout's,
    // weighed beforehand as the paper's measured object masses) at the grasp point measured
    // through the arm (encoders and forward kinematics on a robot).
    const Vec3 object = bodyPosition(f_.d.get(), ids_.object_body);
    if (held && f_.closing) {
      const PlatformState now = platform();
      f_.controller.setPayload(out_.scene.object_mass_kg,
                               now.R_WB.transpose() * (tool() - now.p_W));
    } else {
      f_.controller.setPayload(0.0);
    }
    const double rise = object.z() - object0_.z();
    out_.object_lift_max_m = std::max(out_.object_lift_max_m, rise);
    bool& contact = out_.events[kContactEvent];
    if (held && !contact && t >= ref_.grasp_time_s - settings_.contact_window_before_s &&
        t <= ref_.grasp_time_s + settings_.contact_window_after_s) {
      contact = true;
      out_.touch_time_s = t;
      out_.ee_offset_at_touch_m = (tool() - object).head<2>().norm();
    }
    ever_held_ = ever_held_ || held;
    touched_ = touched_ || c.finger_on[0] || c.finger_on[1];
    if (held && contact && rise > settings_.lift_height_m) lifted_ = true;
    return c;
  }

  // The throw and the place carry their payload from the start and release it at t_g.
  bool releases() const { return basket_.has_value() || place_; }
  // When after t_g the release is judged: the throw's retention, the place's placed [s].
  double judgedAfterS() const {
    return basket_ ? scene_.basket.retention_after_s : scene_.place.settle_s;
  }
  // The payload's name in the details.
  const char* payload() const { return basket_ ? "the ball" : "the object"; }

  // The payload between the pads, the pads on it, before the settle phase: the ball centred on
  // the grasp point, the box with its grasp point there (upright, the pads grasp_depth below
  // its top face).
  void holdObject() {
    const Vec3 p =
        basket_ ? tool()
                : Vec3(tool() + scene_.grasp.held_offset_m -
                       Vec3(0.0, 0.0, 0.5 * scene_.object.size_m.z() - scene_.grasp.depth_m));
    for (int k = 0; k < 3; ++k)
      f_.d->qpos[ids_.object_q + k] = p[k];
    f_.d->qpos[ids_.object_q + 3] = 1.0;
    f_.d->qpos[ids_.object_q + 4] = f_.d->qpos[ids_.object_q + 5] = f_.d->qpos[ids_.object_q + 6] =
        0.0;
    const double half = basket_ ? scene_.basket.ball_radius_m : 0.5 * out_.scene.width_m;
    const double touch = robot_.gripper.open_m - robot_.gripper.pad_half_thickness_m - half;
    for (int f = 0; f < 2; ++f)
      f_.d->qpos[ids_.finger_q[f]] = std::max(0.0, touch);
    mj_forward(f_.m.get(), f_.d.get());
  }

  // The release (throw and place): held when the gripper opens at t_g, off the pads within
  // kReleaseWindowS, never on the robot again; then the task's judgement (judgeThrow,
  // judgePlace). While held, the controller feeds the payload's mass forward.
  void observeRelease(double t, const Contacts& c) {
    const bool on_robot = c.finger_on[0] || c.finger_on[1] || !c.robot_on_object.empty();
    if (c.held() && f_.closing) {
      const PlatformState now = platform();
      f_.controller.setPayload(out_.scene.object_mass_kg,
                               now.R_WB.transpose() * (tool() - now.p_W));
    } else {
      f_.controller.setPayload(0.0);
    }
    const double t_r = ref_.grasp_time_s;
    if (t < t_r) {
      held_at_release_ = c.held();
      if (!c.held() && t >= 0.0 && release_detail_.empty())
        release_detail_ = fmt::format("{} slipped from the pads at t = {:.2f} s", payload(), t);
      return;
    }
    if (!separated_) {
      // Off the robot once it stays off for kSeparationS (the opening pads may brush it).
      if (on_robot) {
        free_since_ = -1.0;
      } else if (free_since_ < 0.0) {
        free_since_ = t;
      }
      if (free_since_ >= 0.0 && t - free_since_ >= kSeparationS) {
        separated_ = true;
        out_.touch_time_s = free_since_;
      } else if (t > t_r + kReleaseWindowS && release_detail_.empty()) {
        release_detail_ = fmt::format("{} still on the robot {:.2f} s after the release", payload(),
                                      kReleaseWindowS);
      }
    } else if (on_robot && !recontact_) {
      recontact_ = true;
      recontact_detail_ =
          fmt::format("{} touched the robot again at t = {:.2f} s ({})", payload(), t,
                      c.robot_on_object.empty() ? std::string("a pad") : c.robot_on_object);
      if (release_detail_.empty() && !place_) release_detail_ = recontact_detail_;
    }
    t_last_ = t;
    // The throw's retention is judged once, at its time; the place's placement at the end of
    // the flight (finishPlace), so that nothing done to the box after its time goes unseen.
    if (basket_) {
      const bool judging = !judged_ && t >= t_r + judgedAfterS();
      judged_ = judged_ || judging;
      judgeThrow(judging);
    }
  }

  // The throw: wholly inside the basket at some time (entry), still inside when judged.
  void judgeThrow(bool judging) {
    const double r = scene_.basket.ball_radius_m;
    const Vec3 ball = bodyPosition(f_.d.get(), ids_.object_body);
    const bool inside = basket_->holds(ball, r);
    if (separated_ && inside && !entered_) entered_ = true;
    out_.object_lift_max_m = std::max(out_.object_lift_max_m, ball.z() - basket_->rim_z_m);
    if (!judging) return;
    retained_ = inside;
    if (entered_ && !inside && release_detail_.empty())
      release_detail_ = fmt::format(
          "the ball left the basket: at the judgement it is at ({:.2f}, {:.2f}, {:.2f}) m, the "
          "basket's centre at ({:.2f}, {:.2f})",
          ball.x(), ball.y(), ball.z(), basket_->center_W_m.x(), basket_->center_W_m.y());
    if (!entered_ && release_detail_.empty())
      release_detail_ = fmt::format(
          "the ball never was inside the basket; at the judgement it is at ({:.2f}, {:.2f}, "
          "{:.2f}) m, the basket's centre at ({:.2f}, {:.2f})",
          ball.x(), ball.y(), ball.z(), basket_->center_W_m.x(), basket_->center_W_m.y());
  }

  // The place, judged at the end of the flight when it lasted settle_s past the release: at
  // rest, upright, on its target's support (its centre at the target's height) and within the
  // tolerance of the target horizontally.
  void judgePlace() {
    if (!(t_last_ >= ref_.grasp_time_s + judgedAfterS())) return;
    judged_ = true;
    const Vec3 p = bodyPosition(f_.d.get(), ids_.object_body);
    const Vec3 target = scene_.object.center_W_m;
    const double offset = (p - target).head<2>().norm();
    const Mat3 R = quatToRotation(f_.d->qpos + ids_.object_q + 3);
    const double tilt = rad2deg(std::acos(std::clamp(R(2, 2), -1.0, 1.0)));
    const Vec3 v(f_.d->qvel[ids_.object_v], f_.d->qvel[ids_.object_v + 1],
                 f_.d->qvel[ids_.object_v + 2]);
    out_.place_offset_m = offset;
    std::string why;
    if (std::abs(p.z() - target.z()) > kPlacedHeightToleranceM)
      why = fmt::format("its centre is {:.3f} m {} its target's height",
                        std::abs(p.z() - target.z()), p.z() > target.z() ? "above" : "below");
    else if (offset > scene_.place.tolerance_m)
      why = fmt::format("it lies {:.3f} m from its target (tolerance {} m)", offset,
                        scene_.place.tolerance_m);
    else if (tilt > scene_.place.upright_deg)
      why = fmt::format("it is tilted {:.1f} deg (upright within {} deg)", tilt,
                        scene_.place.upright_deg);
    else if (v.norm() > kPlacedRestSpeedM_S)
      why = fmt::format("it still moves at {:.3f} m/s", v.norm());
    placed_ = why.empty();
    if (!placed_)
      place_detail_ = fmt::format(
          "not placed at the end of the flight, {:.1f} s after the release: {} (at ({:.3f}, "
          "{:.3f}, {:.3f}) m){}",
          t_last_ - ref_.grasp_time_s, why, p.x(), p.y(), p.z(),
          recontact_ ? "; " + recontact_detail_ : std::string());
  }

  // The gate's crossed event: the platform's centre passes the gate's plane (from the side it
  // started on) inside the opening, before anything was touched.
  void observeCrossing(double t) {
    const Vec3 p = platform().p_W;
    const Vec3 r = p - gate_->center_W_m;
    const double side = gate_->normal().dot(r);
    if (side_ < 0.0 && side >= 0.0 && !task_hit_ && !collided_ && !crossed_) {
      const double u = gate_->longAxis().dot(r), w = gate_->shortAxis().dot(r);
      if (std::abs(u) <= 0.5 * scene_.gate.opening_width_m &&
          std::abs(w) <= 0.5 * scene_.gate.opening_height_m) {
        crossed_ = true;
        out_.touch_time_s = t;
      } else if (out_.detail.empty()) {
        out_.detail = fmt::format(
            "the platform passed the gate's plane {:.3f} m along and {:.3f} m across off centre, "
            "outside the opening",
            u, w);
      }
    }
    side_ = side;
  }

  // The labels can no longer change (RunOptions::stop_when_decided). After the contact window
  // the contact label is final, so without contact nothing can change. With contact, the
  // object is out of play when it is not held, lies still on the scene, and the robot (every
  // part within reach_ of the platform centre) stays farther from it than reach_ plus a
  // tracking margin for the rest of the reference: it can be neither held nor lifted again, so
  // lift is final and complete false. (Closed fingers alone do not decide it: the object can
  // push force-limited fingers apart.)
  bool decided(double t, const Contacts& contacts) {
    if (gate_ || releases()) return false;  // they end at a contact, or fly out
    if (t <= ref_.grasp_time_s + settings_.contact_window_after_s) return false;
    if (!out_.events[kContactEvent]) return true;
    if (contacts.held() || !contacts.object_on_scene || steps_ % 25 != 0) return false;
    const Vec3 object = bodyPosition(f_.d.get(), ids_.object_body);
    const bool still = (object - object_last_).norm() < 0.002;  // over 25 steps (50 ms)
    object_last_ = object;
    if (!still) return false;
    constexpr double kTrackingMargin = 0.2;  // [m], above the largest tracking error seen
    const double clear = reach_ + kTrackingMargin + 0.5 * std::sqrt(2.0) * out_.scene.width_m;
    const Vec3 p(f_.d->qpos[ids_.platform_q], f_.d->qpos[ids_.platform_q + 1],
                 f_.d->qpos[ids_.platform_q + 2]);
    if ((p - object).norm() <= clear) return false;
    const std::size_t from =
        std::min(ref_.p_b.size() - 1, static_cast<std::size_t>(std::max(0.0, t) * ref_.rate_hz));
    for (std::size_t k = from; k < ref_.p_b.size(); ++k)
      if ((ref_.p_b[k] - object).norm() <= clear) return false;
    return true;
  }

  // Tracking errors over the trajectory and the log at the reference rate.
  void record(double t, Phase phase, const Step& s, const Contacts& contacts,
              std::vector<LogRow>* log, const StepObserver& observer) {
    const bool moving = phase == Phase::kTrack;
    const bool logging = steps_ % log_every_ == 0;
    if (!moving && !(logging && log != nullptr) && !(logging && observer)) return;
    const Vec3 plate = tool();
    // The planned end-effector position (at the reference's attitude).
    Vec3 ee_plan = Vec3::Zero();
    if (moving || (logging && log != nullptr))
      ee_plan = flat_.forward(s.reference.a_W, s.reference.j_W).R_WB *
                    (robot_.platform.p_B_D_m + s.p_D_ref) +
                s.reference.p_W;
    if (moving) {
      const double e = (s.platform.p_W - s.reference.p_W).norm();
      err2_sum_ += e * e;
      ++err_count_;
      out_.tracking_max_m = std::max(out_.tracking_max_m, e);
      out_.ee_tracking_max_m = std::max(out_.ee_tracking_max_m, (plate - ee_plan).norm());
    }
    if (!logging) return;
    if (log != nullptr) {
      LogRow row;
      row.t = t;
      row.p_ref_W = s.reference.p_W;
      row.p_W = s.platform.p_W;
      row.ee_ref_W = ee_plan;
      row.ee_W = plate;
      if (ids_.object_body >= 0) row.object_W = bodyPosition(f_.d.get(), ids_.object_body);
      for (int i = 0; i < 3; ++i)
        row.joints[i] = f_.d->qpos[ids_.shoulder_q[i]];
      row.R_WB = s.platform.R_WB;
      row.tilt_deg = rad2deg(std::acos(std::clamp(s.platform.R_WB(2, 2), -1.0, 1.0)));
      row.thrust_n = s.thrust_n;
      row.gripper = 0.5 * (f_.d->qpos[ids_.finger_q[0]] + f_.d->qpos[ids_.finger_q[1]]);
      row.finger_contacts = contacts.finger_on[0] + contacts.finger_on[1];
      log->push_back(row);
    }
    if (observer) observer(f_.m.get(), f_.d.get(), t);
  }

  // The labels at the end of the run.
  Outcome finish() {
    out_.simulated_s = steps_ * dt_;
    out_.tracking_rms_m = err_count_ > 0 ? std::sqrt(err2_sum_ / err_count_) : 0.0;
    if (gate_)
      finishGate();
    else if (basket_)
      finishThrow();
    else if (place_)
      finishPlace();
    else
      finishGrasp();
    const std::string contradiction = outcomeContradiction(out_.task, out_.events, out_.failure);
    TALON_DEMAND(contradiction.empty(),
                 "Simulator: an outcome that contradicts itself: " + contradiction);
    return out_;
  }

  // The failures of any task, named first in this order: the time budget, divergence, a crash
  // (kNone when none happened).
  Failure anyTaskFailure() const {
    if (timed_out_) return Failure::kTimeBudget;
    if (diverged_) return Failure::kDiverged;
    if (crashed_) return Failure::kCrash;
    return Failure::kNone;
  }

  // The gate's events (kCrossedEvent, kClearEvent) and its failure.
  void finishGate() {
    const bool clear = crossed_ && !task_hit_;
    const bool complete =
        clear && !crashed_ && !diverged_ && !collided_ && !pad_hit_ && !timed_out_;
    out_.events = {crossed_, clear, complete};
    if (const Failure any = anyTaskFailure(); any != Failure::kNone)
      out_.failure = any;
    else if (task_hit_)
      out_.failure = Failure::kHitGate;
    else if (collided_ || pad_hit_)
      out_.failure = Failure::kRobotCollision;
    else if (!crossed_)
      out_.failure = Failure::kMissedGate;
    else
      out_.failure = Failure::kNone;
    if (out_.detail.empty() && out_.failure == Failure::kMissedGate)
      out_.detail = "the platform never passed the gate's plane";
  }

  // The release event of the throw and the place: held when the gripper opened, off the pads
  // within kReleaseWindowS. The thrown ball must never touch the robot again (its flight is the
  // release's); a placed object may be brushed by the departing pads, which counts through what
  // it does to the placement (judgePlace).
  bool released() const {
    return held_at_release_ && separated_ && (place_ || !recontact_) &&
           out_.touch_time_s <= ref_.grasp_time_s + kReleaseWindowS;
  }

  // The throw's events (kReleaseEvent, kEntryEvent, retention) and its failure.
  void finishThrow() {
    const bool release = released();
    const bool entry = release && entered_;
    const bool collided = collided_ || pad_hit_ || task_hit_;
    const bool retention =
        entry && judged_ && retained_ && !crashed_ && !diverged_ && !collided && !timed_out_;
    out_.events = {release, entry, retention};
    if (const Failure any = anyTaskFailure(); any != Failure::kNone)
      out_.failure = any;
    else if (collided)
      out_.failure = Failure::kRobotCollision;
    else if (!release)
      out_.failure = Failure::kNotReleased;
    else if (!entry)
      out_.failure = Failure::kMissedBasket;
    else if (!retention)
      out_.failure = Failure::kBouncedOut;
    else
      out_.failure = Failure::kNone;
    finishReleaseDetail();
  }

  // The place's events (kReleaseEvent, kPlacedEvent, complete) and its failure.
  void finishPlace() {
    if (!diverged_) judgePlace();
    const bool release = released();
    const bool placed = release && judged_ && placed_;
    const bool collided = collided_ || pad_hit_;
    const bool complete = placed && !crashed_ && !diverged_ && !collided && !timed_out_;
    out_.events = {release, placed, complete};
    if (const Failure any = anyTaskFailure(); any != Failure::kNone)
      out_.failure = any;
    else if (collided_)
      out_.failure = Failure::kRobotCollision;
    else if (pad_hit_)
      out_.failure = Failure::kPadHitTable;
    else if (!release)
      out_.failure = Failure::kNotReleased;
    else if (!placed)
      out_.failure = Failure::kMisplaced;
    else
      out_.failure = Failure::kNone;
    if (out_.detail.empty() && out_.failure == Failure::kMisplaced)
      out_.detail = judged_ ? place_detail_
                            : std::string("the flight ended before the placement could be judged");
    finishReleaseDetail();
  }

  void finishReleaseDetail() {
    if (out_.detail.empty() && out_.failure != Failure::kNone) out_.detail = release_detail_;
    if (out_.detail.empty() && !held_at_release_)
      out_.detail = fmt::format("{} was not between the pads when the gripper opened", payload());
  }

  // The grasp's labels (the same contact rule: held = both fingers).
  void finishGrasp() {
    const Contacts end = contactsOf(f_.m.get(), f_.d.get(), ids_);
    const bool held_end = !diverged_ && end.held() && !end.object_on_scene;
    const Vec3 object_end = bodyPosition(f_.d.get(), ids_.object_body);
    const bool contact = out_.events[kContactEvent];
    const bool lift = contact && lifted_;
    const bool complete = lift && held_end && !crashed_ && !diverged_ && !collided_ && !pad_hit_ &&
                          !pressed_ && !timed_out_;
    out_.events = {contact, lift, complete};
    // A moving object's displacement is from its cart (which carries it on).
    const double displaced =
        moving_
            ? (object_end - object0_ - (bodyPosition(f_.d.get(), ids_.cart_body) - cart0_)).norm()
            : (object_end - object0_).norm();
    if (const Failure any = anyTaskFailure(); any != Failure::kNone)
      out_.failure = any;
    else if (collided_)
      out_.failure = Failure::kRobotCollision;
    else if (pad_hit_)
      out_.failure = Failure::kPadHitTable;
    else if (pressed_)
      out_.failure = Failure::kPressedIntoTable;
    else if (complete)
      out_.failure = Failure::kNone;
    else if (lift)
      out_.failure = Failure::kDropped;
    else if (contact)
      out_.failure = Failure::kNotLifted;
    else if (displaced > 0.02 || ever_held_ || touched_)
      out_.failure = Failure::kPushedObject;
    else
      out_.failure = Failure::kNoContact;
    if (out_.detail.empty() && out_.failure == Failure::kPushedObject)
      out_.detail = fmt::format("object moved {:.3f} m", displaced);
    if (out_.detail.empty() && out_.failure == Failure::kNotLifted)
      out_.detail = fmt::format("highest rise {:.4f} m < lift_height_m {} m",
                                out_.object_lift_max_m, settings_.lift_height_m);
  }

  const ModelIds& ids_;
  const robot::RobotParams& robot_;
  const scene::Scene& scene_;
  const SimSettings& settings_;
  Reference ref_;  // the reference flown (a replanner may switch it)
  const robot::DeltaArm arm_;
  const robot::FlatnessMap flat_;
  Flight& f_;
  RunOptions options_;
  const bool fresh_;      // this rollout makes the flight's model (a single rollout, not a leg)
  const bool first_;      // the flight's first rollout: the settle phase, the robot's initial state
  const bool last_;       // the flight's last rollout: the hover after the reference
  double start_s_ = 0.0;  // the flight's simulated time at this rollout's t = 0 [s]
  Outcome out_;
  Vec3 object0_ = Vec3::Zero();
  Vec3 object_last_ = Vec3::Zero();  // object position at the last decided() check
  double reach_ = 0.0;               // robot parts within this of the platform centre [m]
  double dt_ = 0.0, t_close_ = 0.0, servo_step_ = 0.0, cos_crash_ = 0.0;
  double pad_step_ = 0.0;  // gripper target rate limit [m/step]
  int log_every_ = 1;
  int steps_ = 0;
  bool crashed_ = false, diverged_ = false, lifted_ = false, ever_held_ = false;
  bool collided_ = false, pad_hit_ = false, pressed_ = false, touched_ = false;
  bool timed_out_ = false;               // the wall-time budget ran out
  std::optional<scene::GatePose> gate_;  // the gate task's gate, posed by the condition
  bool crossed_ = false, task_hit_ = false;
  std::optional<scene::BasketPose> basket_;  // the throw task's basket, posed by the condition
  bool held_at_release_ = false, separated_ = false, recontact_ = false, entered_ = false;
  bool judged_ = false, retained_ = false;
  bool place_ = false;               // the place task (its target is the scene's object pose)
  bool moving_ = false;              // the moving task (the object rides its cart)
  Vec3 v0_W_ = Vec3::Zero();         // the moving task's cart velocity at t = 0 [m/s]
  Vec3 cart0_ = Vec3::Zero();        // the cart's position at the start [m]
  double next_observation_s_ = 0.0;  // when the next observation is due (trajectory time) [s]
  Rng observation_rng_{0};           // the observations' per-sample noise
  std::vector<ObjectObservation> observations_;
  bool placed_ = false;           // the place's judgement
  double t_last_ = -1.0;          // the last trajectory time observed after the release [s]
  double free_since_ = -1.0;      // since when the payload has been off the robot (-1: on it)
  std::string release_detail_;    // the first thing that went wrong with the ball or the object
  std::string recontact_detail_;  // when and where the released payload touched the robot
  std::string place_detail_;      // why the placement was not placed
  double side_ = 0.0;        // the platform's signed distance to the gate's plane, last step [m]
  double pressing_n_ = 0.0;  // filtered object-table force while held [N]
  double err2_sum_ = 0.0;
  int err_count_ = 0;
};

}  // namespace

std::string referenceProblem(const Reference& ref, const SimSettings& settings) {
  if (!(ref.rate_hz >= 1.0 && ref.rate_hz <= 1000.0))
    return fmt::format("reference rate {} Hz outside [1, 1000] Hz", ref.rate_hz);
  if (ref.p_b.size() < 2) return "the reference has fewer than 2 samples";
  const std::size_t n = ref.p_b.size();
  if (ref.v_b.size() != n || ref.a_b.size() != n || ref.j_b.size() != n || ref.p_D.size() != n ||
      ref.v_D.size() != n)
    return "the reference's sample lists differ in length";
  if (!(ref.duration() <= settings.max_reference_s))
    return fmt::format("the reference lasts {:.4g} s, beyond max_reference_s {} s", ref.duration(),
                       settings.max_reference_s);
  // A grasp time after the end means "never close the gripper" (hover tests).
  if (!(ref.grasp_time_s >= 0.0) || !std::isfinite(ref.grasp_time_s))
    return fmt::format("grasp time {} s is negative or not finite", ref.grasp_time_s);
  constexpr double kFar = 1e3;  // [m], [m/s], ...: beyond any flight in a room
  for (const std::vector<Vec3>* list : {&ref.p_b, &ref.v_b, &ref.a_b, &ref.j_b, &ref.p_D, &ref.v_D})
    for (const Vec3& x : *list)
      if (!x.allFinite() || x.cwiseAbs().maxCoeff() > kFar)
        return "the reference has non-finite or far-away (> 1e3) samples";
  return "";
}

Outcome Simulator::run(const Reference& ref, const VecX& task_entries, std::uint64_t seed,
                       const RunOptions& options) const {
  const std::string bad = referenceProblem(ref, settings_);
  if (!bad.empty()) throw InputError("cannot fly this reference: " + bad);
  const int entries = scene_.conditionSize() - 6;
  if (task_entries.size() != entries)
    throw InputError(fmt::format("the {} task's rollout takes {} condition entries, not {}",
                                 enumName(scene_.task), entries, task_entries.size()));
  if (!task_entries.allFinite())
    throw InputError("cannot fly in this scene: its condition's task entries are not finite");
  Flight flight(robot_, settings_);
  Rollout rollout(flight, model_, *ids_, robot_, scene_, settings_, ref, task_entries,
                  SceneSample::draw(settings_, seed), true, options);
  rollout.observeWith(Rng::forStream(seed, 0x0B5E));
  return rollout.run(options.log, options.observer);
}

}  // namespace talon::sim

namespace talon::sim {

MissionFlight::MissionFlight(const robot::RobotParams& robot, const scene::Scene& world,
                             std::vector<NamedObject> objects, const SimSettings& settings,
                             std::uint64_t seed)
    : robot_(robot), settings_(settings), objects_(std::move(objects)) {
  settings_.validate();
  if (objects_.empty()) throw InputError("a mission's flight needs at least one object");
  mjcf_ = buildMjcf(robot_, world, settings_, Vec3(0.0, 0.0, kBuildHeight), {}, objects_);
  model_ = compileModel(mjcf_);
  flight_ = std::make_unique<Flight>(robot_, settings_);
  flight_->m.reset(mj_copyModel(nullptr, model_));
  flight_->d.reset(mj_makeData(flight_->m.get()));
  Rng rng = Rng::forStream(seed, 0x4D15);
  const PerceptionError e = perceptionError(settings_.perception);
  for (const NamedObject& o : objects_) {
    ids_.push_back(ModelIds::resolve(model_, kMissionObjectPrefix + o.name));
    yaw_rad_.push_back(deg2rad(rng.uniform(-e.yaw_deg, e.yaw_deg)));
    poseFreeBody(flight_->d.get(), ids_.back().object_q, o.spec.center_W_m, yaw_rad_.back());
  }
  mj_forward(flight_->m.get(), flight_->d.get());
}

MissionFlight::~MissionFlight() {
  flight_.reset();
  if (model_ != nullptr) mj_deleteModel(model_);
}

Outcome MissionFlight::fly(const Reference& ref, const scene::Scene& leg_scene, int object,
                           const Vec2& perception_offset, bool last, const RunOptions& options) {
  if (const std::string bad = referenceProblem(ref, settings_); !bad.empty())
    throw InputError("cannot fly this leg: " + bad);
  if (object < 0 || object >= static_cast<int>(objects_.size()))
    throw InputError(fmt::format("the mission's flight has no object {}", object));
  if (ended_) throw InputError("the mission's flight has ended: its last leg has flown");
  if (leg_scene.task != scene::TaskKind::kGrasp && leg_scene.task != scene::TaskKind::kPlace)
    throw InputError(
        fmt::format("a mission's leg grasps or places, not {}", enumName(leg_scene.task)));
  if (flight_->started && (ref.p_b.front() - last_end_W_).norm() > 1e-3)
    throw InputError(fmt::format(
        "the leg starts at ({:.3f}, {:.3f}, {:.3f}) m, not where the last ended ({:.3f}, {:.3f}, "
        "{:.3f}) m",
        ref.p_b.front().x(), ref.p_b.front().y(), ref.p_b.front().z(), last_end_W_.x(),
        last_end_W_.y(), last_end_W_.z()));
  SceneSample sample;
  const scene::ObjectSpec& spec = objects_[object].spec;
  sample.object_mass_kg = spec.mass_kg;
  sample.friction = spec.friction;
  sample.offset_m = perception_offset;
  sample.yaw_rad = yaw_rad_[object];
  sample.width_m = spec.size_m.x();
  sample.perception = settings_.perception;
  Rollout rollout(*flight_, model_, ids_[object], robot_, leg_scene, settings_, ref, VecX(), sample,
                  last, options);
  Outcome out = rollout.run(options.log, options.observer);
  last_end_W_ = ref.p_b.back();
  ended_ = last;
  return out;
}

Vec3 MissionFlight::objectCentre(int i) const {
  return bodyPosition(flight_->d.get(), ids_.at(i).object_body);
}

double MissionFlight::objectTiltDeg(int i) const {
  const Mat3 R = quatToRotation(flight_->d->qpos + ids_.at(i).object_q + 3);
  return rad2deg(std::acos(std::clamp(R(2, 2), -1.0, 1.0)));
}

Vec3 MissionFlight::toolPosition() const {
  return sim::toolPosition(flight_->d.get(), ids_.front().plate_body,
                           robot::DeltaArm(robot_.delta).tool());
}

double MissionFlight::simulatedS() const {
  return flight_->t_sim;
}

}  // namespace talon::sim
