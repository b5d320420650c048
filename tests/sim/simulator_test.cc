#include "talon/sim/simulator.h"

#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "talon/core/error.h"
#include "talon/init/heuristic.h"
#include "talon/opt/optimizer.h"
#include "talon/robot/delta_arm.h"
#include "talon/sim/mjcf.h"
#include "talon/sim/report.h"
#include "temp_dir.h"

namespace talon::sim {
namespace {

class SimulatorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new scene::Scene(scene::loadScene(scene::defaultScenePath()));
    simulator_ = new Simulator(robot_, *scene_, loadSimSettings(defaultSimPath()));
  }
  static void TearDownTestSuite() {
    delete simulator_;
    delete scene_;
  }

  /// The demo condition.
  static scene::Condition demo() {
    return scene::Condition::fromVector((Vec6() << -1.5, 0.2, 0.5, 1.5, -0.3, 0.4).finished());
  }
  /// The optimized trajectory of the demo condition (heuristic start, the full offline budget).
  static VecX plannedZ(const opt::ProblemModel& deployed) {
    const opt::ProblemModel problem =
        deployed.withIterationLimit(deployed.settings().lbfgs.offline_max_iterations);
    const init::HeuristicInitializer h(robot_, *scene_, init::HeuristicSettings{}, traj::ZLayout{});
    const opt::Endpoints ends = problem.endpoints(demo());
    opt::Workspace ws(problem);
    const opt::OptimizationResult r =
        opt::optimize(problem, demo(), h.initialize(ends.start_W, ends.end_W).z, ws);
    EXPECT_TRUE(r.passed);
    return r.z;
  }
  static Reference referenceOf(const opt::ProblemModel& problem, const VecX& z) {
    traj::MincoS3 minco;
    problem.buildTrajectory(demo(), z, &minco);
    return Reference::fromMinco(minco, problem.graspTime(z));
  }

  static inline robot::RobotParams robot_;
  static inline scene::Scene* scene_ = nullptr;
  static inline Simulator* simulator_ = nullptr;
};

// Stop 31 (issue 22, probe 381): MuJoCo's warnings went to stdout, into a command's result under
// --quiet, and to MUJOCO_LOG.TXT in the working folder; a simulator sends them to stderr only.
TEST_F(SimulatorTest, MujocoWarningsGoToStderrOnly) {
  const std::filesystem::path log = std::filesystem::current_path() / "MUJOCO_LOG.TXT";
  const bool had_log = std::filesystem::exists(log);
  const auto size = had_log ? std::filesystem::file_size(log) : 0;
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  mju_warning("a warning of the test 31");
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(out, "");
  EXPECT_NE(err.find("MuJoCo warning: a warning of the test 31"), std::string::npos) << err;
  EXPECT_EQ(std::filesystem::exists(log), had_log);
  if (had_log) {
    EXPECT_EQ(std::filesystem::file_size(log), size);
  }
}

TEST_F(SimulatorTest, HoverHoldsPositionAndAttitude) {
  std::vector<LogRow> log;
  const Outcome o = simulator_->hover(Vec3(-1.0, 0.5, 1.5), 5.0, &log);
  EXPECT_NE(o.failure, Failure::kCrash);
  EXPECT_NE(o.failure, Failure::kDiverged);
  double worst_p = 0.0, worst_tilt = 0.0;
  for (const LogRow& r : log)
    if (r.t >= 0.0) {
      worst_p = std::max(worst_p, (r.p_W - r.p_ref_W).norm());
      worst_tilt = std::max(worst_tilt, r.tilt_deg);
    }
  EXPECT_LE(worst_p, 0.02);
  EXPECT_LE(worst_tilt, 2.0);
  EXPECT_GE(log.back().t, 5.0 - 1e-9);
}

TEST_F(SimulatorTest, EndEffectorAgreesWithForwardKinematicsWhileTheArmMoves) {
  // Hover while the end effector sweeps down to the grasp extension and sideways.
  Reference r;
  const Vec3 p(0.8, -0.8, 1.6);
  for (int k = 0; k <= 300; ++k) {
    const double s = 0.5 - 0.5 * std::cos(M_PI * k / 150.0);
    r.p_b.push_back(p);
    r.v_b.push_back(Vec3::Zero());
    r.a_b.push_back(Vec3::Zero());
    r.j_b.push_back(Vec3::Zero());
    r.p_D.push_back(
        robot_.delta.home_D_m +
        s * Vec3(0.03, -0.02, robot_.delta.grasp_extension_m - robot_.delta.home_D_m.z()));
    r.v_D.push_back(Vec3::Zero());
  }
  r.grasp_time_s = 1e9;
  std::vector<LogRow> log;
  RunOptions logging;
  logging.log = &log;
  simulator_->run(r, 0, logging);
  const robot::DeltaArm arm(robot_.delta);
  double worst = 0.0, moved = 0.0;
  for (const LogRow& row : log) {
    if (row.t < 0.0) continue;
    const robot::DeltaFkResult fk = arm.forward(row.joints);
    ASSERT_TRUE(fk.reachable);
    const Vec3 fk_W = row.R_WB * (robot_.platform.p_B_D_m + fk.p_D_m) + row.p_W;
    worst = std::max(worst, (fk_W - row.ee_W).norm());
    moved = std::max(moved, (row.joints - log.front().joints).norm());
  }
  EXPECT_GT(moved, 0.3);  // the arm did move
  EXPECT_LE(worst, 0.002);
}

TEST_F(SimulatorTest, PlannedGraspSucceeds) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  const VecX z = plannedZ(problem);
  const Outcome o = simulator_->run(referenceOf(problem, z), 1);
  EXPECT_TRUE(o.events[kContactEvent]);
  EXPECT_TRUE(o.events[kLiftEvent]);
  EXPECT_TRUE(o.complete()) << failureName(o.failure) << " " << o.detail;
  EXPECT_EQ(o.failure, Failure::kNone);
  EXPECT_LE(o.ee_offset_at_touch_m, 0.03);
  // Determinism: the same inputs give the same outcome, field by field.
  const Outcome again = simulator_->run(referenceOf(problem, z), 1);
  EXPECT_EQ(again.touch_time_s, o.touch_time_s);
  EXPECT_EQ(again.tracking_rms_m, o.tracking_rms_m);
  EXPECT_EQ(again.object_lift_max_m, o.object_lift_max_m);
}

TEST_F(SimulatorTest, GraspWaypointMovedSidewaysMissesTheObject) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  VecX z = plannedZ(problem);
  z[6 * 2 + 1] += 0.08;  // platform y of the grasp waypoint w_3
  const Outcome o = simulator_->run(referenceOf(problem, z), 1);
  EXPECT_FALSE(o.events[kContactEvent]) << failureName(o.failure);
  EXPECT_FALSE(o.complete());
  EXPECT_TRUE(o.failure == Failure::kNoContact || o.failure == Failure::kPushedObject)
      << failureName(o.failure) << " " << o.detail;
}

// The planned reference of @p z up to t_g + @p after, then one rest-to-rest piece of
// @p seconds moving the platform by @p move_W (the arm holds its pose).
Reference spliced(const opt::ProblemModel& problem, const scene::Condition& c, const VecX& z,
                  double after, const Vec3& move_W, double seconds) {
  traj::MincoS3 planned;
  problem.buildTrajectory(c, z, &planned);
  const double t_g = problem.graspTime(z);
  const double t_splice = t_g + after;
  Mat63 head, tail = Mat63::Zero();
  for (int d = 0; d < 3; ++d)
    head.col(d) = planned.derivative(t_splice, d);
  tail.col(0) = head.col(0);
  tail.col(0).head<3>() += move_W;
  traj::MincoS3 piece;
  piece.reset(head, tail, 1);
  piece.generate(Mat6X(6, 0), VecX::Constant(1, seconds));
  Reference r = Reference::fromMinco(planned, t_g);
  const std::size_t keep = static_cast<std::size_t>(std::round(t_splice * r.rate_hz));
  for (auto* v : {&r.p_b, &r.v_b, &r.a_b, &r.j_b, &r.p_D, &r.v_D})
    v->resize(keep);
  const Reference tail_ref = Reference::fromMinco(piece, 0.0, r.rate_hz);
  for (std::size_t k = 1; k < tail_ref.p_b.size(); ++k) {
    r.p_b.push_back(tail_ref.p_b[k]);
    r.v_b.push_back(tail_ref.v_b[k]);
    r.a_b.push_back(tail_ref.a_b[k]);
    r.j_b.push_back(tail_ref.j_b[k]);
    r.p_D.push_back(tail_ref.p_D[k]);
    r.v_D.push_back(tail_ref.v_D[k]);
  }
  return r;
}

// dropped: a squeeze whose friction holds the box's weight with a 25 % margin, then from
// t_g + 0.3 s a 1.0 m climb in 1.2 s (~4 m/s^2 peak: the box needs 40 % more than its weight);
// with the default squeeze (10.4 N) the same flight keeps the box.
TEST_F(SimulatorTest, AClimbBeyondTheGripsFrictionDropsTheObject) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  const VecX z = plannedZ(problem);
  const Reference climb = spliced(problem, demo(), z, 0.3, Vec3(0, 0, 1.0), 1.2);
  const Outcome strong = simulator_->run(climb, 1);
  EXPECT_TRUE(strong.complete()) << failureName(strong.failure) << " " << strong.detail;
  SimSettings weak = loadSimSettings(defaultSimPath());
  const double weight_n = strong.scene.object_mass_kg * robot_.platform.gravity_m_s2;
  const double squeeze_n = 1.25 * weight_n / (2.0 * strong.scene.friction);
  weak.gripper_torque_fraction *= squeeze_n / weak.gripperForceN();
  const Outcome o = Simulator(robot_, *scene_, weak).run(climb, 1);
  EXPECT_TRUE(o.events[kContactEvent]);
  EXPECT_TRUE(o.events[kLiftEvent]);
  EXPECT_FALSE(o.complete());
  EXPECT_EQ(o.failure, Failure::kDropped) << failureName(o.failure) << " " << o.detail;
}

// not_lifted: the planned grasp, then the platform slides 0.3 m on at the grasp height: the box
// is held by both pads but never leaves the table.
TEST_F(SimulatorTest, AGraspThatNeverRisesIsNotLifted) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  const VecX z = plannedZ(problem);
  const Outcome o = simulator_->run(spliced(problem, demo(), z, 0.05, Vec3(0.3, 0, 0), 1.5), 1);
  EXPECT_TRUE(o.events[kContactEvent]);
  EXPECT_FALSE(o.events[kLiftEvent]);
  EXPECT_FALSE(o.complete());
  EXPECT_LT(o.object_lift_max_m, loadSimSettings(defaultSimPath()).lift_height_m);
  EXPECT_EQ(o.failure, Failure::kNotLifted) << failureName(o.failure) << " " << o.detail;
}

// pressed_into_table: the planned grasp, then the platform sinks 3 cm and stays there, pushing
// the held box into the table through the pads' friction. That force is bounded by the grip
// (measured ~4.3 N here before the box slips in the pads, far under the shipped 30 N limit), so
// the test uses a 2 N limit to construct the case.
TEST_F(SimulatorTest, PushingTheHeldBoxDownIsPressedIntoTable) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  const VecX z = plannedZ(problem);
  SimSettings strict = loadSimSettings(defaultSimPath());
  strict.table_force_limit_n = 2.0;
  const Simulator simulator(robot_, *scene_, strict);
  const Outcome o = simulator.run(spliced(problem, demo(), z, 0.05, Vec3(0, 0, -0.03), 0.8), 1);
  EXPECT_TRUE(o.events[kContactEvent]);
  EXPECT_FALSE(o.complete());
  EXPECT_GT(o.table_force_max_n, strict.table_force_limit_n);
  EXPECT_EQ(o.failure, Failure::kPressedIntoTable) << failureName(o.failure) << " " << o.detail;
}

// pad_hit_table: hovering ever lower over a free part of the table, the first contact is a
// finger pad's (the lowest part of the robot), named as such.
TEST_F(SimulatorTest, APadOnTheTableIsPadHitTable) {
  double first_hit_z = 0.0;
  Outcome first;
  for (double z = 1.10; z > 0.75; z -= 0.01) {
    const Outcome o = simulator_->hover(Vec3(0.2, 0.2, z), 1.0);
    if (o.failure == Failure::kPadHitTable || o.failure == Failure::kRobotCollision) {
      first_hit_z = z;
      first = o;
      break;
    }
  }
  ASSERT_GT(first_hit_z, 0.0) << "no contact down to the table top";
  EXPECT_EQ(first.failure, Failure::kPadHitTable) << first.detail;
  EXPECT_NE(first.detail.find("hit the table"), std::string::npos) << first.detail;
  EXPECT_FALSE(first.complete());
  EXPECT_NE(first.detail.find("finger"), std::string::npos) << first.detail;  // a pad geom
}

TEST_F(SimulatorTest, TrajectoryIntoTheTableIsARobotCollision) {
  // A straight rest-to-rest flight at table height through the table.
  traj::MincoS3 minco;
  Mat63 head = Mat63::Zero(), tail = Mat63::Zero();
  head.col(0) << -1.5, 0.0, 0.6, robot_.delta.home_D_m;
  tail.col(0) << 1.5, 0.0, 0.6, robot_.delta.home_D_m;
  minco.reset(head, tail, 1);
  minco.generate(Mat6X(6, 0), VecX::Constant(1, 3.0));
  const Outcome o = simulator_->run(Reference::fromMinco(minco, 1.5), 0);
  EXPECT_EQ(o.failure, Failure::kRobotCollision) << failureName(o.failure);
  EXPECT_NE(o.detail.find("hit the table"), std::string::npos) << o.detail;
  EXPECT_FALSE(o.complete());
}

// The planned grasp moved 5 cm down: the optimizer's terms catch it (the pass test fails) and
// the simulator does too (the gripper hits the table or the box: robot_collision, not complete).
TEST_F(SimulatorTest, GraspMovedIntoTheTableIsCaughtByOptimizerAndSimulator) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  VecX z = plannedZ(problem);
  const traj::ZLayout layout = problem.settings().layout();
  for (int i = 0; i < layout.waypoints(); ++i) {
    // Lower the whole path near the grasp by 5 cm (the grasp waypoint and its neighbours).
    if (std::abs(i + 1 - layout.graspWaypoint()) <= 1) layout.platform(z, i).z() -= 0.05;
  }
  opt::Workspace ws(problem);
  const double j = problem.evaluate(demo(), problem.variablesFromZ(z), nullptr, ws);
  const opt::TermValues terms = ws.terms();
  const double penalties =
      j - terms[static_cast<int>(opt::Term::kEnergy)] - terms[static_cast<int>(opt::Term::kTime)];
  EXPECT_FALSE(opt::passes(problem.settings(), j, penalties)) << "penalties " << penalties;
  const Outcome o = simulator_->run(referenceOf(problem, z), 1);
  EXPECT_FALSE(o.complete());
  EXPECT_EQ(o.failure, Failure::kRobotCollision) << failureName(o.failure) << " " << o.detail;
}

// One finger on the object is not a grasp: a grasp point moved sideways by the object's
// half-width leaves one pad touching.
TEST_F(SimulatorTest, OneFingerTouchingIsNotComplete) {
  const opt::ProblemModel problem(robot_, *scene_,
                                  opt::loadOptimizerSettings(opt::defaultOptimizerPath()));
  VecX z = plannedZ(problem);
  const traj::ZLayout layout = problem.settings().layout();
  layout.platform(z, layout.graspWaypoint() - 1).y() += 0.045;
  const Outcome o = simulator_->run(referenceOf(problem, z), 1);
  EXPECT_FALSE(o.complete()) << o.detail;
  EXPECT_FALSE(o.events[kContactEvent]);
  // pushed_object: one pad moved the box without the other holding it.
  EXPECT_EQ(o.failure, Failure::kPushedObject) << failureName(o.failure) << " " << o.detail;
}

// Stop 31 (issue 22, probe 515 and its re-run): export-mjcf's start must leave the platform and
// the hanging arm clear of the tables, the obstacles and the object.
TEST_F(SimulatorTest, ARestingStartClearsTablesObstaclesAndTheObject) {
  EXPECT_EQ(restingStartProblem(robot_, *scene_, Vec3(0.0, 0.0, 2.0)), "");
  EXPECT_NE(restingStartProblem(robot_, *scene_, Vec3(0.0, 0.0, 0.5)).find("collision sphere"),
            std::string::npos);
  // A 0.3 m box on the ground 2 m from the table, the platform 0.15 m above it.
  scene::Scene big = *scene_;
  big.object.center_W_m = Vec3(2.0, 0.0, 0.15);
  big.object.size_m = Vec3(0.3, 0.3, 0.3);
  const std::string inside = restingStartProblem(robot_, big, Vec3(2.0, 0.0, 0.45));
  EXPECT_NE(inside.find("or the object"), std::string::npos) << inside;
  EXPECT_EQ(restingStartProblem(robot_, big, Vec3(2.0, 0.0, 1.5)), "");
}

// Stop 31 (issue 22, probe 298): an outcome file whose labels contradict each other was shown.
// The simulator's rule, checked on every outcome it makes and on every outcome file read.
TEST(OutcomeFile, LabelsThatContradictEachOtherAreRefused) {
  const auto grasp = [](bool contact, bool lift, bool complete, Failure f) {
    return outcomeContradiction(scene::TaskKind::kGrasp, {contact, lift, complete}, f);
  };
  EXPECT_EQ(grasp(true, true, true, Failure::kNone), "");
  EXPECT_EQ(grasp(true, true, false, Failure::kDropped), "");
  EXPECT_EQ(grasp(true, false, false, Failure::kNotLifted), "");
  EXPECT_EQ(grasp(false, false, false, Failure::kPushedObject), "");
  EXPECT_EQ(grasp(true, true, false, Failure::kPadHitTable), "");
  EXPECT_NE(grasp(false, true, false, Failure::kDropped), "");
  EXPECT_NE(grasp(true, false, true, Failure::kNone), "");
  EXPECT_NE(grasp(true, true, true, Failure::kCrash), "");
  EXPECT_NE(grasp(true, true, false, Failure::kNone), "");
  EXPECT_NE(grasp(true, false, false, Failure::kNoContact), "");
  EXPECT_NE(grasp(false, false, false, Failure::kHitGate), "");  // not the grasp's failure
  const auto gate = [](bool crossed, bool clear, bool complete, Failure f) {
    return outcomeContradiction(scene::TaskKind::kGate, {crossed, clear, complete}, f);
  };
  EXPECT_EQ(gate(true, true, true, Failure::kNone), "");
  EXPECT_EQ(gate(true, false, false, Failure::kHitGate), "");
  EXPECT_EQ(gate(false, false, false, Failure::kHitGate), "");
  EXPECT_EQ(gate(false, false, false, Failure::kMissedGate), "");
  EXPECT_EQ(gate(true, true, false, Failure::kCrash), "");
  EXPECT_NE(gate(true, true, false, Failure::kHitGate), "");      // clear, yet hit
  EXPECT_NE(gate(true, false, false, Failure::kMissedGate), "");  // crossed, yet missed
  EXPECT_NE(gate(false, true, false, Failure::kCrash), "");       // clear without crossed
  EXPECT_NE(gate(false, false, false, Failure::kDropped), "");    // not the gate's failure
  const test::TempDir tmp;
  const auto refusal = [&](const std::string& text) {
    try {
      readOutcomeFile(tmp.write("o.json", text));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string head = R"({"trajectory_checksum": "fnv1a64:0", "task": "grasp", )";
  EXPECT_EQ(
      refusal(head + R"("contact": true, "lift": true, "complete": true, "failure": "none"})"), "");
  EXPECT_NE(
      refusal(head + R"("contact": true, "lift": false, "complete": true, "failure": "none"})")
          .find("its labels contradict: complete without lift"),
      std::string::npos);
  EXPECT_NE(refusal(head + R"("contact": true, "lift": true, "complete": true, "failure": "won"})")
                .find("not a failure name"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"contact": true, "lift": true, "complete": true, "failure": "none"})")
                .find("no trajectory_checksum"),
            std::string::npos);
  // A gate outcome names the gate's events; the grasp's do not stand in for them.
  const std::string gate_head = R"({"trajectory_checksum": "fnv1a64:0", "task": "gate", )";
  EXPECT_EQ(
      refusal(gate_head +
              R"("crossed": true, "clear": false, "complete": false, "failure": "hit_gate"})"),
      "");
  EXPECT_NE(
      refusal(gate_head + R"("contact": true, "lift": true, "complete": true, "failure": "none"})")
          .find("not an outcome file"),
      std::string::npos);
  EXPECT_NE(refusal(R"({"trajectory_checksum": "fnv1a64:0", "task": "juggle", "failure": "none"})")
                .find("not a task name"),
            std::string::npos);
}

}  // namespace
}  // namespace talon::sim
