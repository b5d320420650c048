#include <fmt/format.h>

#include <memory>
#include <string>

#include "cli_util.h"
#include "commands.h"
#include "talon/robot/delta_arm.h"
#include "talon/robot/robot_params.h"

namespace talon::cli {

namespace {

struct RobotOptions {
  std::string robot_file = robot::defaultRobotPath();
  std::string point;
  std::string joints;
};

std::string unreachableReason(const robot::DeltaArm& arm, const Vec3& p_D) {
  const robot::DeltaMargins g = arm.margins(p_D);
  for (int i = 0; i < 3; ++i)
    if (g[i] > 0.0 || !std::isfinite(g[i]))
      return fmt::format("outside the workspace: arm {} cannot reach", i);
  return "outside the workspace";
}

void runIk(const RobotOptions& options) {
  const Vec3 p_D = parseVec3(options.point, "--point");
  const robot::RobotParams params = robot::loadRobotParams(options.robot_file);
  const robot::DeltaArm arm(params.delta);
  const robot::DeltaIkResult ik = arm.inverse(p_D);
  nlohmann::ordered_json out;
  if (!ik.reachable) {
    out["joints"] = nullptr;
    out["feasible"] = false;
    out["reason"] = unreachableReason(arm, p_D);
  } else {
    out["joints"] = toJson(ik.joints_rad);
    out["feasible"] = ik.within_limits;
    if (!ik.within_limits) out["reason"] = "joint limit exceeded";
  }
  printJson(out);
}

void runFk(const RobotOptions& options) {
  const Vec3 joints = parseVec3(options.joints, "--joints");
  const robot::RobotParams params = robot::loadRobotParams(options.robot_file);
  const robot::DeltaArm arm(params.delta);
  const robot::DeltaFkResult fk = arm.forward(joints);
  nlohmann::ordered_json out;
  if (!fk.reachable) {
    out["point"] = nullptr;
    out["feasible"] = false;
    out["reason"] = "the forearms cannot close the chain for these joint angles";
  } else {
    out["point"] = toJson(fk.p_D_m);
    out["feasible"] = fk.within_limits;
    if (!fk.within_limits) out["reason"] = "joint limit exceeded";
  }
  printJson(out);
}

}  // namespace

void registerRobotCommands(CLI::App& app) {
  auto options = std::make_shared<RobotOptions>();
  CLI::App* robot = app.add_subcommand("robot", "Kinematics of the aerial manipulator");
  robot->require_subcommand(1);

  CLI::App* ik = robot->add_subcommand(
      "ik", "Delta-arm inverse kinematics: end-effector point in F_D [m] -> joint angles [rad]");
  ik->add_option("--point", options->point, "End-effector position X,Y,Z in the delta frame [m]")
      ->required();
  ik->add_option("--robot", options->robot_file, "Robot file (YAML)");
  ik->callback([options] { runIk(*options); });

  CLI::App* fk = robot->add_subcommand(
      "fk", "Delta-arm forward kinematics: joint angles [rad] -> end-effector point in F_D [m]");
  fk->add_option("--joints", options->joints, "Joint angles A,B,C [rad] (0 = horizontal, + = down)")
      ->required();
  fk->add_option("--robot", options->robot_file, "Robot file (YAML)");
  fk->callback([options] { runFk(*options); });
}

}  // namespace talon::cli
