#include "talon/sim/mjcf.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "talon/core/error.h"
#include "talon/robot/delta_arm.h"
#include "talon/sim/simulator.h"

namespace talon::sim {

namespace {
std::string v3(const Vec3& v) {
  return fmt::format("{:.9g} {:.9g} {:.9g}", v.x(), v.y(), v.z());
}

std::string primitiveGeom(const scene::Primitive& p, const std::string& name,
                          const std::string& rgba) {
  switch (p.shape) {
    case scene::Shape::kBox:
      return fmt::format(R"(    <geom name="{}" type="box" pos="{}" size="{}" rgba="{}"/>)", name,
                         v3(p.center_W_m), v3(p.half_extents_m), rgba) +
             "\n";
    case scene::Shape::kCylinder:
      return fmt::format(
                 R"(    <geom name="{}" type="cylinder" pos="{}" size="{:.9g} {:.9g}" rgba="{}"/>)",
                 name, v3(p.center_W_m), p.half_extents_m.x(), p.half_extents_m.z(), rgba) +
             "\n";
    case scene::Shape::kSphere:
      return fmt::format(R"(    <geom name="{}" type="sphere" pos="{}" size="{:.9g}" rgba="{}"/>)",
                         name, v3(p.center_W_m), p.half_extents_m.x(), rgba) +
             "\n";
  }
  return "";
}
}  // namespace

std::string restingStartProblem(const robot::RobotParams& robot, const scene::Scene& scene,
                                const Vec3& start_W) {
  // The tables, the obstacles and the object (which scene clearance leaves out: the grasp
  // reaches it).
  const auto clearance = [&](const Vec3& p) {
    return scene.hasObject()
               ? std::min(scene.clearance(p), scene.objectPrimitive().signedDistance(p))
               : scene.clearance(p);
  };
  const double platform = clearance(start_W) - robot.platform.collision_radius_m;
  if (!(platform >= 0.0))
    return fmt::format(
        "the platform's collision sphere at the start reaches {:.3f} m into a "
        "table, an obstacle or the object",
        -platform);
  // The arm at home, down to its lowest point (rods and fingers).
  const Vec3 plate = start_W + robot.platform.p_B_D_m + robot.delta.home_D_m;
  const double arm = clearance(plate - Vec3(0.0, 0.0, kBelowPlateM));
  if (!(arm >= 0.0) || !(clearance(plate) >= 0.0))
    return "the arm hanging at home at the start is inside a table, an obstacle or the object";
  return "";
}

std::string buildMjcf(const robot::RobotParams& robot, const scene::Scene& scene,
                      const SimSettings& settings, const Vec3& start_W, const ArmMasses& masses,
                      const std::vector<NamedObject>& objects) {
  const robot::DeltaArmParams& d = robot.delta;
  const robot::DeltaArm arm(d);
  const Vec3 p_BD = robot.platform.p_B_D_m;
  const double platform_mass = robot.platform.mass_kg - masses.total();
  const Vec3 fk0 = arm.plate(arm.forward(Vec3::Zero()).p_D_m);  // plate centre at joint angles 0
  // A start the simulator can fly from: inside its runaway sphere, and high enough that the
  // arm at home (where the settle phase takes it), rods and fingers included, is above the
  // ground.
  if (!start_W.allFinite() || !(start_W.norm() < kRunawayRadiusM))
    throw InputError(
        fmt::format("start ({:.3g}, {:.3g}, {:.3g}) m is not inside the simulator's "
                    "{} m sphere about the origin",
                    start_W.x(), start_W.y(), start_W.z(), kRunawayRadiusM));
  const double lowest = start_W.z() + (p_BD + d.home_D_m).z() - kBelowPlateM - scene.ground_z_m;
  if (!(lowest >= 0.0))
    throw InputError(
        fmt::format("start z {:.3g} m puts the hanging arm {:.3f} m below the "
                    "ground (the platform must be at least {:.3f} m high)",
                    start_W.z(), -lowest, start_W.z() - lowest));

  const Vec3 inertia = robot.platform.inertia_diag_kg_m2;
  std::string x;
  x += "<mujoco model=\"talon\">\n";
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"auto\"/>\n";
  x += fmt::format(
      "  <option timestep=\"{:.9g}\" gravity=\"0 0 {:.9g}\" integrator=\"Euler\" solver=\"Newton\" "
      "iterations=\"{}\" tolerance=\"{:.9g}\"/>\n",
      settings.timestep_s, -robot.platform.gravity_m_s2, settings.solver_iterations,
      settings.solver_tolerance);
  x += "  <size nconmax=\"200\" njmax=\"600\"/>\n";
  x += "  <visual><global offwidth=\"640\" offheight=\"480\"/></visual>\n";
  // Collision classes: the world (ground, tables, obstacles) has contype 1, the object 1 with
  // conaffinity 3, every robot geom contype 2 / conaffinity 1: the robot touches the world and
  // the object, never itself.
  x += "  <default>\n"
       "    <geom condim=\"3\" friction=\"0.5 0.005 0.0001\" solref=\"0.005 1\" solimp=\"0.95 0.99 "
       "0.001\" contype=\"1\" conaffinity=\"1\"/>\n"
       "    <equality solref=\"0.005 1\"/>\n"
       "    <default class=\"robot\"><geom contype=\"2\" conaffinity=\"1\"/></default>\n"
       "    <default class=\"link\"><geom contype=\"2\" conaffinity=\"1\" rgba=\"0.3 0.3 0.35 "
       "1\"/></default>\n"
       "  </default>\n";
  x += "  <worldbody>\n";
  x += "    <light pos=\"0 0 4\" dir=\"0 0 -1\" directional=\"true\"/>\n";
  x += fmt::format(
      "    <geom name=\"ground\" type=\"plane\" pos=\"0 0 {:.9g}\" size=\"6 6 0.1\" rgba=\"0.85 "
      "0.85 0.8 1\"/>\n",
      scene.ground_z_m);
  for (std::size_t i = 0; i < scene.tables.size(); ++i)
    x += primitiveGeom(scene.tables[i], fmt::format("table{}", i), "0.6 0.45 0.3 1");
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i)
    x += primitiveGeom(scene.obstacles[i], fmt::format("obstacle{}", i), "0.5 0.55 0.6 1");

  // The object (a mission's objects: one free box each, body, joint and geom named alike).
  // The moving task's object also touches its cart (contype 4).
  const int object_affinity = scene.task == scene::TaskKind::kMoving ? 7 : 3;
  const auto box = [&](const std::string& name, const scene::ObjectSpec& o, const char* rgba) {
    x += fmt::format("    <body name=\"{0}\" pos=\"{1}\">\n      <freejoint name=\"{0}\"/>\n", name,
                     v3(o.center_W_m));
    x += fmt::format(
        "      <geom name=\"{}\" type=\"box\" size=\"{}\" mass=\"{:.9g}\" friction=\"{:.9g} "
        "0.005 0.0001\" conaffinity=\"{}\" rgba=\"{}\"/>\n    </body>\n",
        name, v3(0.5 * o.size_m), o.mass_kg, o.friction, object_affinity, rgba);
  };
  if (!objects.empty()) {
    const char* colours[] = {"0.85 0.2 0.2 1", "0.2 0.45 0.85 1", "0.2 0.7 0.3 1",
                             "0.9 0.6 0.1 1",  "0.6 0.3 0.8 1",   "0.3 0.75 0.75 1"};
    for (std::size_t i = 0; i < objects.size(); ++i)
      box(kMissionObjectPrefix + objects[i].name, objects[i].spec, colours[i % 6]);
  } else if (scene.hasObject()) {
    box("object", scene.object, "0.85 0.2 0.2 1");
  }
  // The moving task's cart: a plate under the object on two slides along the table top, driven
  // by velocity servos. It touches the object (which it carries by friction) and the robot
  // (contype 4, conaffinity 2), not the table it glides over (no z freedom: the slides hold
  // its height); its slides end at the edges of the table under it (the cart stops there). Its
  // own friction is low (kCartFriction): MuJoCo's contact takes the larger of the two, so the
  // box's (the rollout's randomized one) is the contact's.
  if (scene.task == scene::TaskKind::kMoving) {
    const scene::MotionSpec& mo = scene.motion;
    const Vec3 half = 0.5 * mo.cart_size_m;
    const Vec3 c =
        scene.object.center_W_m - Vec3(0.0, 0.0, 0.5 * scene.object.size_m.z() + half.z());
    Vec2 lo = Vec2::Zero(), hi = Vec2::Zero();
    for (const scene::Primitive& t : scene.tables)
      if (((c - t.center_W_m).head<2>().cwiseAbs().array() <= t.half_extents_m.head<2>().array())
              .all()) {
        lo = (t.center_W_m - t.half_extents_m - c).head<2>() + half.head<2>();
        hi = (t.center_W_m + t.half_extents_m - c).head<2>() - half.head<2>();
      }
    x += fmt::format("    <body name=\"cart\" pos=\"{}\">\n", v3(c));
    x += fmt::format(
        "      <joint name=\"cart_x\" type=\"slide\" axis=\"1 0 0\" limited=\"true\" "
        "range=\"{:.9g} {:.9g}\"/>\n      <joint name=\"cart_y\" type=\"slide\" axis=\"0 1 0\" "
        "limited=\"true\" range=\"{:.9g} {:.9g}\"/>\n",
        lo.x(), hi.x(), lo.y(), hi.y());
    x += fmt::format(
        "      <geom name=\"cart\" type=\"box\" size=\"{}\" mass=\"{:.9g}\" contype=\"4\" "
        "conaffinity=\"2\" friction=\"{:.9g} 0.005 0.0001\" rgba=\"0.35 0.35 0.4 1\"/>\n    "
        "</body>\n",
        v3(half), mo.cart_mass_kg, kCartFriction);
  }
  // The gate: a mocap body at the gate's centre whose attitude each rollout sets from its
  // condition; its bars are the planner's (scene::gatePose), here in the gate's frame. Their
  // margin equals their gap: contacts within kGateSensingM are reported (the flown clearance)
  // but exert no force until the surfaces touch.
  if (scene.task == scene::TaskKind::kGate) {
    const scene::GatePose upright = scene::gatePose(scene.gate, 0.0, 0.0);
    x +=
        fmt::format("    <body name=\"gate\" mocap=\"true\" pos=\"{}\">\n", v3(upright.center_W_m));
    for (int i = 0; i < 4; ++i)
      x += fmt::format(
          "      <geom name=\"gate_bar{}\" type=\"box\" pos=\"{}\" size=\"{}\" margin=\"{:.9g}\" "
          "gap=\"{:.9g}\" rgba=\"0.9 0.5 0.1 1\"/>\n",
          i, v3(upright.bars[i].center_W_m - upright.center_W_m), v3(upright.bars[i].half_m),
          kGateSensingM, kGateSensingM);
    x += "    </body>\n";
  }
  // The throw: the ball (the free "object", placed between the pads by each rollout) and the
  // basket, a mocap body posed by the condition with the planner's walls (scene::basketPose).
  // The walls' priority makes their contact parameters the contact's: the ball bounces off
  // them with its damping ratio, and off the pads (which squeeze it) as any contact does.
  if (scene.task == scene::TaskKind::kThrow) {
    const scene::BasketSpec& b = scene.basket;
    x += fmt::format(
        "    <body name=\"object\" pos=\"{}\">\n      <freejoint name=\"object\"/>\n"
        "      <geom name=\"object\" type=\"sphere\" size=\"{:.9g}\" mass=\"{:.9g}\" "
        "friction=\"{:.9g} 0.005 0.0001\" conaffinity=\"3\" rgba=\"0.8 0.9 0.2 1\"/>\n"
        "    </body>\n",
        v3(start_W + Vec3(0.0, 0.0, -0.3)), b.ball_radius_m, b.ball_mass_kg, b.ball_friction);
    const scene::BasketPose centred = scene::basketPose(b, 0.0, 0.0);
    const double tau = kBallContactSteps * settings.timestep_s;  // 1 / omega [s]
    x += fmt::format("    <body name=\"basket\" mocap=\"true\" pos=\"{}\">\n",
                     v3(centred.center_W_m));
    for (std::size_t i = 0; i < centred.walls.size(); ++i)
      x += fmt::format(
          "      <geom name=\"basket{}\" type=\"box\" pos=\"{}\" size=\"{}\" priority=\"1\" "
          "solref=\"{:.9g} {:.9g}\" friction=\"{:.9g} 0.005 0.0001\" rgba=\"0.45 0.3 0.15 1\"/>\n",
          i == 0 ? std::string("_floor") : fmt::format("_wall{}", i),
          v3(centred.walls[i].center_W_m - centred.center_W_m), v3(centred.walls[i].half_m),
          -1.0 / (tau * tau), -2.0 * b.ball_damping_ratio / tau, b.ball_friction);
    x += "    </body>\n";
  }

  // The platform with its rotors and the delta arm's upper arms and forearm rods.
  x +=
      fmt::format("    <body name=\"platform\" pos=\"{}\">\n      <freejoint name=\"platform\"/>\n",
                  v3(start_W));
  x += fmt::format("      <inertial pos=\"0 0 0\" mass=\"{:.9g}\" diaginertia=\"{}\"/>\n",
                   platform_mass, v3(inertia));
  x += fmt::format(
      "      <geom name=\"platform_body\" class=\"robot\" type=\"box\" size=\"{0:.9g} {0:.9g} "
      "{1:.9g}\" mass=\"0\" rgba=\"0.2 0.2 0.25 1\"/>\n",
      robot::kBodyHalfWidthM, robot::kBodyHalfHeightM);
  const double l = robot.rotors.arm_length_m;
  for (int i = 0; i < 4; ++i) {
    const double a = deg2rad(45.0 + 90.0 * i);
    const Vec3 r(l * std::cos(a), l * std::sin(a), 0.0);
    x += fmt::format(
        "      <geom name=\"rotor{}\" class=\"robot\" type=\"cylinder\" pos=\"{}\" size=\"{:.9g} "
        "{:.9g}\" mass=\"0\" rgba=\"0.1 0.4 0.8 0.6\"/>\n",
        i, v3(r), robot::kRotorRadiusM, robot::kRotorHalfThicknessM);
    x += fmt::format(
        "      <geom name=\"boom{}\" class=\"link\" type=\"capsule\" fromto=\"0 0 0 {}\" "
        "size=\"0.008\" mass=\"0\"/>\n",
        i, v3(r));
    x += fmt::format("      <site name=\"rotor{}\" pos=\"{}\" size=\"0.01\"/>\n", i, v3(r));
  }
  for (int i = 0; i < 3; ++i) {
    const double phi = deg2rad(120.0 * i);
    const Vec3 shoulder = p_BD + arm.shoulder(i);
    // Upper-arm frame: x radial, y tangential (the hinge axis: positive = downward), z up.
    x += fmt::format("      <body name=\"upper{}\" pos=\"{}\" euler=\"0 0 {:.9g}\">\n", i,
                     v3(shoulder), phi);
    x += fmt::format(
        "        <joint name=\"shoulder{}\" type=\"hinge\" axis=\"0 1 0\" range=\"{:.9g} {:.9g}\" "
        "limited=\"true\" armature=\"0.002\" damping=\"0.01\"/>\n",
        i, d.joint_min_rad - kHingeLimitMarginRad, d.joint_max_rad + kHingeLimitMarginRad);
    x += fmt::format(
        "        <geom class=\"link\" type=\"capsule\" fromto=\"0 0 0 {:.9g} 0 0\" size=\"0.007\" "
        "mass=\"{:.9g}\"/>\n",
        d.upper_arm_m, masses.upper_arm);
    const Vec3 rod(d.effector_radius_m - d.base_radius_m - d.upper_arm_m, 0.0, fk0.z());
    for (int s = 0; s < 2; ++s) {
      const double y = s == 0 ? kRodHalfSpacing : -kRodHalfSpacing;
      x += fmt::format("        <body name=\"rod{}{}\" pos=\"{:.9g} {:.9g} 0\">\n", i,
                       s == 0 ? "a" : "b", d.upper_arm_m, y);
      // A universal joint at the elbow: one hinge along the shoulder axis, one across the rod.
      // The plate's point constraint at the other end fixes the rod's direction; a ball joint
      // would add a spin about the rod's own axis that nothing constrains (six null modes,
      // 15 % of a step's cost; labels unchanged, docs/BENCHMARKS.md).
      const Vec3 across = rod.cross(Vec3::UnitY()).normalized();
      for (int h = 0; h < 2; ++h)
        x += fmt::format(
            "          <joint name=\"elbow{}{}{}\" type=\"hinge\" axis=\"{}\" damping=\"0.0005\" "
            "armature=\"0.0001\"/>\n",
            i, s == 0 ? "a" : "b", h, h == 0 ? "0 1 0" : v3(across));
      x += fmt::format(
          "          <geom class=\"link\" type=\"capsule\" fromto=\"0 0 0 {}\" size=\"0.003\" "
          "mass=\"{:.9g}\"/>\n",
          v3(rod), masses.rod);
      x += "        </body>\n";
    }
    x += "      </body>\n";
  }
  x += "    </body>\n";

  // The end plate and the gripper (fingers close along y).
  const Vec3 plate_W = start_W + p_BD + fk0;
  const robot::GripperParams& grip = robot.gripper;
  const double open = grip.open_m;
  // Finger pads from the fingertip (below the grasp point) up to just under the plate.
  const double pad_bottom = d.tool_z_m - d.fingertip_below_grasp_m,
               pad_top = -grip.pad_top_below_plate_m;
  const double h = 0.5 * (pad_top - pad_bottom), pad_centre = 0.5 * (pad_top + pad_bottom);
  x += fmt::format("    <body name=\"plate\" pos=\"{}\">\n      <freejoint name=\"plate\"/>\n",
                   v3(plate_W));
  x += fmt::format(
      "      <geom class=\"link\" type=\"cylinder\" size=\"{:.9g} 0.004\" mass=\"{:.9g}\" "
      "rgba=\"0.7 0.7 0.7 1\"/>\n",
      d.effector_radius_m + 0.01, masses.plate);
  x += fmt::format(
      "      <geom class=\"link\" type=\"box\" size=\"0.012 {:.9g} 0.004\" pos=\"0 0 0.008\" "
      "mass=\"0\"/>\n",
      open + 0.01);
  for (int s = 0; s < 2; ++s) {
    const double sign = s == 0 ? 1.0 : -1.0;
    const char* name = s == 0 ? "finger_l" : "finger_r";
    x += fmt::format("      <body name=\"{}\" pos=\"0 {:.9g} 0\">\n", name, sign * open);
    x += fmt::format(
        "        <joint name=\"{}\" type=\"slide\" axis=\"0 {:.9g} 0\" range=\"0 {:.9g}\" "
        "limited=\"true\" damping=\"2\"/>\n",
        name, -sign, open);
    x += fmt::format(
        "        <geom name=\"{}\" class=\"robot\" type=\"box\" pos=\"0 0 {:.9g}\" size=\"{:.9g} "
        "{:.9g} {:.9g}\" mass=\"{:.9g}\" friction=\"0.5 0.005 0.0001\" "
        "rgba=\"0.95 0.75 0.1 1\"/>\n",
        name, pad_centre, grip.pad_half_length_m, grip.pad_half_thickness_m, h, masses.finger);
    x += "      </body>\n";
  }
  x += "    </body>\n";
  x += "  </worldbody>\n";

  // Close the parallelograms on the plate.
  x += "  <equality>\n";
  for (int i = 0; i < 3; ++i) {
    const Vec3 rod(d.effector_radius_m - d.base_radius_m - d.upper_arm_m, 0.0, fk0.z());
    for (int s = 0; s < 2; ++s)
      x += fmt::format("    <connect body1=\"rod{}{}\" body2=\"plate\" anchor=\"{}\"/>\n", i,
                       s == 0 ? "a" : "b", v3(rod));
  }
  x += "  </equality>\n";
  x += "  <contact><exclude body1=\"platform\" body2=\"plate\"/></contact>\n";

  // Servos (PD, torque limited) and the gripper.
  const double kp = settings.servo_kp_nm_rad, kd = settings.servo_kd_nm_s_rad;
  x += "  <actuator>\n";
  for (int i = 0; i < 3; ++i)
    x += fmt::format(
        "    <general name=\"servo{}\" joint=\"shoulder{}\" gainprm=\"{:.9g}\" biastype=\"affine\" "
        "biasprm=\"0 {:.9g} {:.9g}\" forcelimited=\"true\" forcerange=\"{:.9g} {:.9g}\"/>\n",
        i, i, kp, -kp, -kd, -d.servo_torque_max_nm, d.servo_torque_max_nm);
  for (const char* name : {"finger_l", "finger_r"})
    x += fmt::format(
        "    <general name=\"{}\" joint=\"{}\" gainprm=\"1000\" biastype=\"affine\" biasprm=\"0 "
        "-1000 -10\" "
        "forcelimited=\"true\" forcerange=\"{:.9g} {:.9g}\"/>\n",
        name, name, -settings.gripperForceN(), settings.gripperForceN());
  if (scene.task == scene::TaskKind::kMoving)
    for (const char* axis : {"x", "y"})
      x += fmt::format("    <velocity name=\"cart_{0}\" joint=\"cart_{0}\" kv=\"{1:.9g}\"/>\n",
                       axis, kCartServoGain * scene.motion.cart_mass_kg);
  x += "  </actuator>\n</mujoco>\n";
  return x;
}

}  // namespace talon::sim
