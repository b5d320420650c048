/// @file
/// Closed-loop execution of a planned trajectory in MuJoCo (paper section "Simulation Setup"):
/// references sampled at 100 Hz, the cascaded geometric controller, allocation, quadratic
/// thrust with motor lag and saturation, servos with speed and torque limits, the gripper
/// closing before t_g, and real contact. A rollout is a pure function of (trajectory, scene,
/// seed); divergence, NaN or a crash is an outcome, never a process crash.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "talon/robot/robot_params.h"
#include "talon/scene/scene.h"
#include "talon/sim/log.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/settings.h"
#include "talon/traj/samples.h"

struct mjModel_;
struct mjData_;

namespace talon::sim {

/// A rollout whose platform leaves the sphere of this radius about the world origin has
/// diverged (it ends there) [m].
inline constexpr double kRunawayRadiusM = 100.0;
/// How far the rods, fingers and pads reach past the plate's centre [m] (the robot's extent).
inline constexpr double kBelowPlateM = 0.12;
/// The distance within which the gate's bars report how close the robot passes [m]
/// (Outcome::gate_clearance_m; contacts without force until the surfaces touch).
inline constexpr double kGateSensingM = 0.05;
/// The ball's contacts with the basket are the linear spring-damper x'' = -omega^2 x -
/// 2 zeta omega x' (MuJoCo's direct solref "-omega^2 -2 zeta omega"), zeta the scene's
/// ball_damping_ratio, 1 / omega this many physics steps: the stiffest contact the step
/// resolves (MuJoCo's own rule for time constants). MuJoCo's time-constant form would scale
/// the stiffness by 1 / zeta^2, 100 x at zeta 0.1, and explode.
inline constexpr double kBallContactSteps = 2.0;

/// The whole-body reference, sampled at a fixed rate (the trajectory file's `samples`).
using Reference = traj::SampledTrajectory;

/// The per-scene randomization drawn from the seed.
struct SceneSample {
  double object_mass_kg = 0.0;                 ///< [kg]
  double friction = 0.0;                       ///< object friction coefficient
  Vec2 offset_m = Vec2::Zero();                ///< object placement offset (x, y) [m]
  double yaw_rad = 0.0;                        ///< object yaw [rad]
  double width_m = 0.06;                       ///< object width and depth [m]
  Perception perception = Perception::kMocap;  ///< the profile the pose error is drawn from
  /// Draws it from @p seed.
  static SceneSample draw(const SimSettings& settings, std::uint64_t seed);
};

/// Why a rollout failed: what happened, in the order a failure is named when several did
/// (the first of time budget, diverged, crash, [gate hit,] robot collision, pad hit, pressed;
/// then the task's own progress). docs/DECISIONS.md quotes the label definitions. The grasp's
/// own failures are no contact .. pressed; the gate's, missed and hit gate; the throw's, not
/// released, missed basket and bounced out; the rest are any task's.
enum class Failure {
  kNone,
  kNoContact,         ///< both pads never on the object in the contact window, nothing moved
  kPushedObject,      ///< touched or moved the object without holding it in the window
  kNotLifted,         ///< held in the window, never raised lift_height_m off its support
  kDropped,           ///< lifted, then not held by both pads (or back on the scene) at the end
  kPadHitTable,       ///< a finger pad touched the table, an obstacle or the ground
  kPressedIntoTable,  ///< pressed the held object into the table beyond the force limit
  kRobotCollision,    ///< a robot part other than the pads touched the object or the scene
  kCrash,             ///< the platform flipped
  kDiverged,          ///< the simulation became unstable
  kTimeBudget,        ///< the wall-time budget max_wall_s ran out
  kMissedGate,        ///< the platform's centre never passed the gate's plane inside the opening
  kHitGate,           ///< a robot part touched a bar of the gate
  kNotReleased,       ///< the ball was not held at t_g, stuck to a pad, or touched the robot again
  kMissedBasket,      ///< released, never wholly inside the basket
  kBouncedOut,        ///< inside the basket, then out of it when retention was judged
  kMisplaced,         ///< released, not at rest upright on its target when placed was judged
  kNotFlown,          ///< the reference cannot be flown (referenceProblem): nothing was simulated
};

/// Why @p ref cannot be flown with @p settings ("" when it can): a rate outside [1, 1000] Hz,
/// fewer than 2 samples, a duration beyond max_reference_s, a negative grasp time, non-finite or
/// far-away (> 1 km) samples.
std::string referenceProblem(const Reference& ref, const SimSettings& settings);
/// Snake-case name ("none", "no_contact", ...: EnumNames<Failure>).
const char* failureName(Failure failure);

/// The grasp's events in Outcome::events (scene::taskEventNames):
///  - contact: both fingers on the object around t_g;
///  - lift: the object raised off the table while held;
///  - complete: lifted, held by both fingers and clear of the scene at the end, no collision,
///    crash or divergence.
inline constexpr int kContactEvent = 0, kLiftEvent = 1;
/// The gate's: crossed (the platform's centre passed the gate's plane inside the opening before
/// anything was touched), clear (crossed, and no robot part ever touched a bar), complete (clear,
/// nothing else touched, no crash or divergence to the end of the rollout).
inline constexpr int kCrossedEvent = 0, kClearEvent = 1;
/// The throw's: release (the ball held when the gripper opened at t_g, off both pads within
/// kReleaseWindowS, and never touching the robot again), entry (released, and the ball wholly
/// inside the basket at some time), retention (entered, and inside BasketSpec::retention_after_s
/// after t_g, the flight ended with nothing else touched, no crash or divergence).
inline constexpr int kReleaseEvent = 0, kEntryEvent = 1;
/// The place's: release (as the throw's, for the carried object), placed (released, and at the
/// end of the flight, at least PlaceSpec::settle_s after t_g, at rest, upright and on its target
/// within PlaceSpec::tolerance_m), complete (placed, the flight ended with nothing else
/// touched, no crash or divergence).
inline constexpr int kPlacedEvent = 1;
/// How soon after the gripper opens the ball (the placed object) must be off both pads [s].
inline constexpr double kReleaseWindowS = 0.2;
/// The ball is off the robot once it has touched no robot part for this long [s] (the opening
/// pads may brush it as they part).
inline constexpr double kSeparationS = 0.03;
/// Placed: at rest below this speed [m/s], its centre within this of its target's height [m].
inline constexpr double kPlacedRestSpeedM_S = 0.05, kPlacedHeightToleranceM = 0.01;

/// The outcome of one rollout.
struct Outcome {
  scene::TaskKind task = scene::TaskKind::kGrasp;  ///< the task whose events these are
  /// The task's execution events (scene::taskEventNames), each implied by the next; the last
  /// one is the task's success.
  std::array<bool, scene::kTaskEvents> events{};
  /// The task succeeded (its last event).
  bool complete() const { return events.back(); }
  Failure failure = Failure::kNone;    ///< why not complete
  std::string detail;                  ///< more about the failure
  SceneSample scene;                   ///< the randomization used
  double touch_time_s = -1.0;          ///< trajectory time of the first two-finger contact [s]
  double ee_offset_at_touch_m = -1.0;  ///< horizontal end-effector-to-object offset at touch [m]
  double tracking_rms_m = 0.0;         ///< platform position error, RMS over the trajectory [m]
  double tracking_max_m = 0.0;         ///< platform position error, max [m]
  double ee_tracking_max_m = 0.0;      ///< end-effector (world) error, max over the trajectory [m]
  double peak_thrust_n = 0.0;          ///< peak collective thrust [N]
  double object_lift_max_m = 0.0;      ///< highest rise of the object [m]
  double table_force_max_n = 0.0;      ///< largest filtered object-table force while held [N]
  double simulated_s = 0.0;            ///< simulated time [s]
  /// The gate: the smallest distance between a robot part and a bar over the rollout [m]
  /// (kGateSensingM when it never came closer; 0 on contact).
  double gate_clearance_m = kGateSensingM;
  /// The place: the object's centre from its target, horizontally, at the end of the flight
  /// (-1: not judged: the flight ended before settle_s after the release, or diverged) [m]
  double place_offset_m = -1.0;
  bool stopped_early = false;  ///< ended once decided (RunOptions::stop_when_decided)
};

/// Indices into the generated model, resolved from its names once per model (a copy of the
/// model keeps them).
struct ModelIds {
  int object_body = -1, object_geom = -1;  ///< the free box (-1: a task without one)
  /// The mocap body the condition poses (the gate, the basket) and its mocap index (-1: none).
  int task_body = -1, task_mocap = -1;
  int platform_body = -1, plate_body = -1;  ///< platform and delta end plate
  int platform_q = -1, platform_v = -1;     ///< qpos / qvel address of the platform's free joint
  int plate_q = -1, object_q = -1;          ///< qpos address of the plate's and object's joints
  int object_v = -1;                        ///< qvel address of the object's free joint
  /// The moving task's cart: its body, the qpos / qvel addresses of its x and y slides and
  /// their velocity actuators (-1: none).
  int cart_body = -1, cart_q[2] = {-1, -1}, cart_v[2] = {-1, -1}, cart_act[2] = {-1, -1};
  int shoulder_q[3] = {-1, -1, -1};  ///< qpos address of each servo hinge
  int servo_act[3] = {-1, -1, -1};   ///< servo actuators
  int finger_act[2] = {-1, -1};      ///< finger actuators (left, right)
  int finger_geom[2] = {-1, -1};     ///< finger pad geoms
  int finger_q[2] = {-1, -1};        ///< qpos address of the finger slides
  /// Free bodies that are part of the scene: a mission's objects other than the leg's.
  std::vector<int> scenery_bodies;
  /// @p body is the scene's: the world, the task's posed body or a scenery body.
  bool isScenery(int body) const;
  /// Resolves every name, the free box @p object as the object (a mission's leg names its own:
  /// kMissionObjectPrefix + name; the mission's other objects are scenery); throws
  /// InternalError if the model lacks one (the object, the gate and the basket are looked up
  /// when the model has them).
  static ModelIds resolve(const mjModel_* model, const std::string& object = "object");
};

/// Called at the reference rate with the model and data (e.g. to render frames).
using StepObserver = std::function<void(const mjModel_*, const mjData_*, double t)>;

/// The moving task's one unknown change of the cart's motion during the approach
/// (scene::MotionSpec): at at_s its velocity command turns by turn_rad and scales by
/// speed_factor, reached at the spec's cart_accel_max_m_s2.
struct MotionChange {
  double at_s = 0.0;          ///< trajectory time of the change [s]
  double speed_factor = 1.0;  ///< the speed is multiplied by this
  double turn_rad = 0.0;      ///< the heading turns by this [rad]
  /// Drawn from @p seed within @p spec's bounds (its own stream: the scene sample is unchanged).
  static MotionChange draw(const scene::MotionSpec& spec, std::uint64_t seed);
};

/// The cart's commanded velocity at trajectory time @p t_s for the condition's velocity
/// @p v0_W and an optional @p change (the one rule of simulator and tests) [m/s].
Vec3 cartVelocity(const scene::MotionSpec& spec, const Vec3& v0_W,
                  const std::optional<MotionChange>& change, double t_s);

/// What the robot sees of the object: its centre at trajectory time t_s (the perception
/// profile's fixed error and the per-sample noise included).
struct ObjectObservation {
  double t_s = 0.0;         ///< [s]
  Vec3 p_W = Vec3::Zero();  ///< [m]
};

/// A closed-loop replanner a rollout consults (the moving task's receding horizon: issue 25;
/// deploy::RecedingHorizon is the one the robot runs). Not thread-safe: one per rollout.
class Replanner {
 public:
  virtual ~Replanner() = default;
  /// Called after each observation, at trajectory time @p t_s, with every observation so far
  /// (newest last, some taken before t = 0 in the settle phase) and the reference being flown.
  /// Returns the reference to fly from now on, in the same time base and equal to @p flying up
  /// to its switch time, or nothing to fly on as before.
  virtual std::optional<Reference> update(double t_s,
                                          const std::vector<ObjectObservation>& observations,
                                          const Reference& flying) = 0;
};

/// How a rollout runs.
struct RunOptions {
  /// End the rollout as soon as its labels cannot change any more (label collection): the
  /// contact window passed without contact, or the gripper has closed past the object without
  /// holding it (its fingers never reopen, so it can neither hold nor lift it again). The
  /// labels contact / lift / complete are those of the full rollout; the failure reason is the
  /// one at the stop (a full rollout may still add, say, a later collision with the table).
  bool stop_when_decided = false;
  std::vector<LogRow>* log = nullptr;  ///< receives one row per reference sample (may be null)
  StepObserver observer;               ///< called at the reference rate (may be empty)
  /// The moving task: the cart's change during the approach (none: constant velocity).
  std::optional<MotionChange> motion_change;
  /// The moving task: consulted after each observation (may be null: the reference is flown
  /// as given, open loop).
  Replanner* replanner = nullptr;
  /// The moving task: receives every observation (may be null).
  std::vector<ObjectObservation>* observations = nullptr;
  /// Receives each reference the rollout switched to, with its switch time (may be null).
  std::vector<std::pair<double, Reference>>* switches = nullptr;
};

/// The simulator of one robot in one scene. The model is compiled once; every run works on
/// its own copy, so run() is thread-safe.
class Simulator {
 public:
  /// Throws talon::InputError if the generated model does not compile.
  Simulator(const robot::RobotParams& robot, const scene::Scene& scene,
            const SimSettings& settings);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Flies @p reference with the randomization of @p seed, in the scene posed by the condition's
  /// task entries @p task_entries (Condition::task: the gate's roll and pitch; none for the
  /// grasp). Throws InputError for a reference that cannot be flown (referenceProblem;
  /// deploy::Session::fly makes that an outcome) or task entries of the wrong number or not
  /// finite.
  Outcome run(const Reference& reference, const VecX& task_entries, std::uint64_t seed,
              const RunOptions& options = {}) const;
  /// The same for a task without condition entries (the grasp).
  Outcome run(const Reference& reference, std::uint64_t seed,
              const RunOptions& options = {}) const {
    return run(reference, VecX(), seed, options);
  }
  /// Hovers at @p p_W for @p seconds (tests, benchmarks).
  Outcome hover(const Vec3& p_W, double seconds, std::vector<LogRow>* log = nullptr) const;

  /// The generated MJCF.
  const std::string& mjcf() const { return mjcf_; }
  const SimSettings& settings() const { return settings_; }

 private:
  robot::RobotParams robot_;
  scene::Scene scene_;
  SimSettings settings_;
  std::string mjcf_;
  mjModel_* model_ = nullptr;      ///< compiled once, never modified (runs copy it)
  std::unique_ptr<ModelIds> ids_;  ///< names resolved once
};

struct Flight;  // the state one flight advances (simulator.cc)

/// One continuous flight through a mission's legs (issue 24): the world's tables and obstacles
/// with every object a free box (buildMjcf's objects), compiled once; each leg a rollout of its
/// own reference with its own labels (its scene's task, its object), flown on from the state
/// the previous leg left: the carried object, the gripper, the controller and the rotors go on,
/// nothing is reset or teleported between legs. The first leg begins with the settle phase, the
/// last ends with the hover after its reference. Not thread-safe (one flight, one thread).
class MissionFlight {
 public:
  /// @p world: the ground, tables and obstacles (its own object is not flown); @p objects rest
  /// where their specs put them, each turned about the vertical by a yaw drawn from @p seed
  /// within the perception profile's yaw error. Throws InputError if the model does not compile.
  MissionFlight(const robot::RobotParams& robot, const scene::Scene& world,
                std::vector<NamedObject> objects, const SimSettings& settings, std::uint64_t seed);
  ~MissionFlight();
  MissionFlight(const MissionFlight&) = delete;
  MissionFlight& operator=(const MissionFlight&) = delete;

  /// Flies the leg @p reference in @p leg_scene, a grasp or a place of objects()[object] (the
  /// scene's object is the leg's: where it was seen to rest, or its place target), and labels
  /// it as a rollout of that task is labelled; @p perception_offset: how far from the object's
  /// true centre the plan saw it (the outcome's SceneSample::offset_m); @p last: the flight ends
  /// with this leg. Throws InputError for a reference that cannot be flown (referenceProblem),
  /// an unknown object, a leg after the last, or a reference that does not start where the
  /// last one ended (1 mm).
  Outcome fly(const Reference& reference, const scene::Scene& leg_scene, int object,
              const Vec2& perception_offset, bool last, const RunOptions& options = {});
  /// Where object @p i is now: its centre (world) [m].
  Vec3 objectCentre(int i) const;
  /// Object @p i's tilt from upright now [deg].
  double objectTiltDeg(int i) const;
  /// The gripper's grasp point now (world) [m].
  Vec3 toolPosition() const;
  /// The simulated time so far, the settle phase included [s].
  double simulatedS() const;
  const std::vector<NamedObject>& objects() const { return objects_; }
  const std::string& mjcf() const { return mjcf_; }

 private:
  robot::RobotParams robot_;
  SimSettings settings_;
  std::vector<NamedObject> objects_;
  std::vector<double> yaw_rad_;  // each object's drawn yaw
  std::string mjcf_;
  mjModel_* model_ = nullptr;
  std::vector<ModelIds> ids_;  // per object, with it as the leg's object
  std::unique_ptr<Flight> flight_;
  Vec3 last_end_W_ = Vec3::Zero();  // where the last leg's reference ended
  bool ended_ = false;              // the last leg has flown
};

}  // namespace talon::sim

namespace talon {
template <>
struct EnumNames<sim::Failure> {
  static constexpr const char* names[] = {
      "none",          "no_contact",         "pushed_object",   "not_lifted",   "dropped",
      "pad_hit_table", "pressed_into_table", "robot_collision", "crash",        "diverged",
      "time_budget",   "missed_gate",        "hit_gate",        "not_released", "missed_basket",
      "bounced_out",   "misplaced",          "not_flown"};
};
}  // namespace talon
