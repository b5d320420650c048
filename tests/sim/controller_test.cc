#include "talon/sim/controller.h"

#include <gtest/gtest.h>

#include <cmath>

namespace talon::sim {
namespace {

TEST(RotorModel, StepResponseHasTheConfiguredTimeConstant) {
  robot::RotorParams p;
  RotorModel rotors(p);
  rotors.setSteady(2.0);
  const double w0 = std::sqrt(2.0 / p.thrust_coeff), w1 = std::sqrt(8.0 / p.thrust_coeff);
  const double dt = 1e-4;
  double t = 0.0;
  const std::array<double, 4> cmd{8.0, 8.0, 8.0, 8.0};
  while (t < p.motor_time_constant_s - 1e-12) {
    rotors.step(cmd, dt);
    t += dt;
  }
  // After one time constant the speed has covered 1 - 1/e of the step.
  const double fraction = (rotors.speeds()[0] - w0) / (w1 - w0);
  EXPECT_NEAR(fraction, 1.0 - std::exp(-1.0), 1e-3);
  for (int k = 0; k < 20000; ++k)
    rotors.step(cmd, dt);
  EXPECT_NEAR(rotors.step(cmd, dt)[0], 8.0, 1e-6);
  // Saturation: a command beyond the rotor's limit gives the maximum thrust.
  const std::array<double, 4> big{50.0, 50.0, 50.0, 50.0};
  for (int k = 0; k < 20000; ++k)
    rotors.step(big, dt);
  EXPECT_NEAR(rotors.step(big, dt)[0], p.thrust_max_n, 1e-6);
}

TEST(RotorModel, AllocationRoundTrips) {
  RotorModel rotors{robot::RotorParams{}};
  const WrenchCommand cmd{20.0, Vec3(0.3, -0.2, 0.05)};
  const WrenchCommand back = rotors.wrench(rotors.allocate(cmd));
  EXPECT_NEAR(back.thrust_n, cmd.thrust_n, 1e-9);
  EXPECT_LE((back.torque_B - cmd.torque_B).norm(), 1e-9);
}

TEST(GeometricController, HoverNeedsWeightOnly) {
  const robot::RobotParams robot;
  GeometricController c(ControllerGains{}, robot.platform.mass_kg,
                        robot.platform.inertia_diag_kg_m2, 9.81);
  PlatformState s;
  s.p_W = Vec3(1, 2, 3);
  PlatformReference r;
  r.p_W = s.p_W;
  const WrenchCommand cmd = c.update(s, r, 0.002);
  EXPECT_NEAR(cmd.thrust_n, robot.platform.mass_kg * 9.81, 1e-9);
  EXPECT_LE(cmd.torque_B.norm(), 1e-12);
  // A payload adds its weight.
  c.setPayload(0.3);
  EXPECT_NEAR(c.update(s, r, 0.002).thrust_n, (robot.platform.mass_kg + 0.3) * 9.81, 1e-9);
  // Hung 10 cm ahead (+x) and 20 cm below, its weight tips the nose down (a +y moment of
  // 0.3 * 9.81 * 0.1 N m); the command cancels it. Straight below, there is no moment.
  c.setPayload(0.3, Vec3(0.1, 0.0, -0.2));
  const WrenchCommand ahead = c.update(s, r, 0.002);
  EXPECT_NEAR(ahead.torque_B.y(), -0.3 * 9.81 * 0.1, 1e-9);
  EXPECT_NEAR(ahead.torque_B.x(), 0.0, 1e-12);
  EXPECT_NEAR(ahead.torque_B.z(), 0.0, 1e-12);
  c.setPayload(0.3, Vec3(0.0, 0.0, -0.2));
  EXPECT_LE(c.update(s, r, 0.002).torque_B.norm(), 1e-12);
}

// A held payload is part of the rotating body: 0.36 kg 25 cm below adds m r^2 = 0.0225 kg m^2
// to the roll inertia, and the command for the same rate error grows with it.
TEST(GeometricController, PayloadAddsItsParallelAxisInertia) {
  const robot::RobotParams robot;
  const ControllerGains gains;
  GeometricController c(gains, robot.platform.mass_kg, robot.platform.inertia_diag_kg_m2, 9.81);
  PlatformState s;
  s.omega_B = Vec3(0.1, 0.0, 0.0);  // rolling, at the reference otherwise
  const PlatformReference r;
  const double alpha = -gains.rate.x() * 0.1;
  EXPECT_NEAR(c.update(s, r, 0.002).torque_B.x(), robot.platform.inertia_diag_kg_m2.x() * alpha,
              1e-12);
  c.reset();
  c.setPayload(0.36, Vec3(0.0, 0.0, -0.25));
  const WrenchCommand held = c.update(s, r, 0.002);
  EXPECT_NEAR(held.torque_B.x(), (robot.platform.inertia_diag_kg_m2.x() + 0.36 * 0.0625) * alpha,
              1e-12);
  EXPECT_NEAR(held.torque_B.y(), 0.0, 1e-12);
  EXPECT_NEAR(held.torque_B.z(), 0.0, 1e-12);
}

}  // namespace
}  // namespace talon::sim
