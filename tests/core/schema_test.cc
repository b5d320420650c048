#include "talon/core/schema.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "error_message.h"
#include "talon/core/error.h"
#include "talon/critic/settings.h"
#include "talon/init/heuristic.h"
#include "talon/opt/settings.h"
#include "talon/robot/robot_params.h"
#include "talon/sim/settings.h"
#include "talon/train/evolution.h"

namespace talon {
namespace {

using test::configErrorOf;

std::string config(const std::string& name) {
  return std::string(TALON_SOURCE_DIR) + "/config/" + name;
}

// Keys in one list and not the other, for a readable failure.
std::string difference(std::vector<std::string> file, std::vector<std::string> declared) {
  std::sort(file.begin(), file.end());
  std::sort(declared.begin(), declared.end());
  std::string out;
  for (const auto& k : declared)
    if (!std::binary_search(file.begin(), file.end(), k)) out += " missing in the file: " + k + ";";
  for (const auto& k : file)
    if (!std::binary_search(declared.begin(), declared.end(), k))
      out += " not declared: " + k + ";";
  return out;
}

// Every shipped settings file names exactly the declared fields: a field added to a struct
// must be added (with its value and comment) to the file, and nothing in a file is ignored.
TEST(Schema, ShippedFilesNameExactlyTheDeclaredFields) {
  EXPECT_EQ(difference(yamlLeafKeys(config("robot.yaml")), robot::RobotParams::schema().keys()),
            "");
  for (const char* f :
       {"optimizer.yaml", "gate/optimizer.yaml", "throw/optimizer.yaml", "place/optimizer.yaml"})
    EXPECT_EQ(difference(yamlLeafKeys(config(f)), opt::OptimizerSettings::schema().keys()), "")
        << f;
  EXPECT_EQ(
      difference(yamlLeafKeys(config("heuristic.yaml")), init::HeuristicSettings::schema().keys()),
      "");
  EXPECT_EQ(difference(yamlLeafKeys(config("sim.yaml")), sim::SimSettings::schema().keys()), "");
  EXPECT_EQ(
      difference(yamlLeafKeys(config("critic.yaml")), critic::CriticSettings::schema().keys()), "");
  for (const char* f : {"evolution.yaml", "evolution-small.yaml"})
    EXPECT_EQ(difference(yamlLeafKeys(config(f)), learn::EvolutionSettings::schema().keys()), "")
        << f;
}

TEST(Schema, ShippedFilesLoadAndValidate) {
  EXPECT_NO_THROW(robot::loadRobotParams(config("robot.yaml")));
  EXPECT_NO_THROW(opt::loadOptimizerSettings(config("optimizer.yaml")));
  EXPECT_NO_THROW(init::loadHeuristicSettings(config("heuristic.yaml")));
  EXPECT_NO_THROW(sim::loadSimSettings(config("sim.yaml")));
  EXPECT_NO_THROW(learn::loadEvolutionSettings(config("evolution.yaml")));
  EXPECT_NO_THROW(critic::loadCriticSettings(config("critic.yaml")));
}

// config/sim-vision.yaml names only its perception profile; every other field takes the
// defaults, which must be the shipped sim.yaml's (else the vision study would change more).
TEST(Schema, TheVisionProfileDiffersFromTheShippedSimulatorInPerceptionOnly) {
  const sim::SimSettings shipped = sim::loadSimSettings(config("sim.yaml"));
  sim::SimSettings vision = sim::loadSimSettings(config("sim-vision.yaml"));
  EXPECT_EQ(vision.perception, sim::Perception::kVision);
  vision.perception = shipped.perception;
  const auto& schema = sim::SimSettings::schema();
  EXPECT_EQ(schema.yaml(vision, ""), schema.yaml(shipped, ""));
}

TEST(Schema, ReadsNestedFieldsDegreesAndRefusesUnknownKeys) {
  YamlReader r = YamlReader::fromString(
      "platform: {mass_kg: 2.5}\ndelta: {joint_min_deg: -30}\nlimits: {tilt_max_deg: 30}\n",
      "robot.yaml");
  robot::RobotParams p;
  robot::RobotParams::schema().read(r, p);
  EXPECT_DOUBLE_EQ(p.platform.mass_kg, 2.5);
  EXPECT_NEAR(p.delta.joint_min_rad, deg2rad(-30.0), 1e-15);
  EXPECT_NEAR(p.limits.tilt_max_rad, deg2rad(30.0), 1e-15);
  EXPECT_DOUBLE_EQ(p.rotors.thrust_max_n, 12.0);  // absent: the default

  YamlReader typo = YamlReader::fromString("platform: {mass_kgg: 2.5}\n", "robot.yaml");
  EXPECT_EQ(configErrorOf([&] { robot::RobotParams::schema().read(typo, p); }),
            "robot.yaml: platform.mass_kgg: unknown field");
}

TEST(Schema, ValidationNamesTheFieldAndItsRange) {
  robot::RobotParams p;
  p.platform.mass_kg = -1.0;
  EXPECT_EQ(configErrorOf([&] { p.validate("robot.yaml"); }),
            "robot.yaml: platform.mass_kg: must be (0, 100] (got -1)");
  p = {};
  p.rotors.thrust_min_n = 20.0;
  EXPECT_NE(configErrorOf([&] { p.validate("robot.yaml"); }).find("rotors.thrust_min_n: must be <"),
            std::string::npos);
  opt::OptimizerSettings o = opt::loadOptimizerSettings(config("optimizer.yaml"));
  o.lbfgs.memory = 2;
  EXPECT_EQ(configErrorOf([&] { o.validate("opt.yaml"); }),
            "opt.yaml: lbfgs.memory: must be [3, 64] (got 2)");
  o = opt::loadOptimizerSettings(config("optimizer.yaml"));
  o.grasp_waypoint = 6;
  EXPECT_NE(configErrorOf([&] { o.validate("opt.yaml"); }).find("grasp_waypoint"),
            std::string::npos);
}

// Without a calibration every plan would pass; the settings refuse that.
TEST(Schema, OptimizerSettingsWithoutTauJAreRefused) {
  EXPECT_NE(configErrorOf([] {
              opt::OptimizerSettings{}.validate("opt.yaml");
            }).find("calibration.tau_J: missing"),
            std::string::npos);
}

// The documented YAML a schema writes reads back to the same settings.
TEST(Schema, WrittenFilesReadBackEqual) {
  const opt::OptimizerSettings o = opt::loadOptimizerSettings(config("optimizer.yaml"));
  const std::string text = opt::OptimizerSettings::schema().yaml(o, "header\nsecond line");
  EXPECT_EQ(text.rfind("# header\n# second line\n", 0), 0u);
  YamlReader r = YamlReader::fromString(text, "written.yaml");
  opt::OptimizerSettings back;
  opt::OptimizerSettings::schema().read(r, back);
  const auto a = opt::OptimizerSettings::schema().rows(o);
  const auto b = opt::OptimizerSettings::schema().rows(back);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(a[i].value, b[i].value) << a[i].key;

  const robot::RobotParams p = robot::loadRobotParams(config("robot.yaml"));
  YamlReader rr = YamlReader::fromString(robot::RobotParams::schema().yaml(p, "robot"), "r.yaml");
  robot::RobotParams pb;
  robot::RobotParams::schema().read(rr, pb);
  EXPECT_NEAR(pb.delta.joint_max_rad, p.delta.joint_max_rad, 1e-15);
  EXPECT_EQ(pb.platform.inertia_diag_kg_m2, p.platform.inertia_diag_kg_m2);
}

TEST(Schema, RowsCarryUnitRangeAndDoc) {
  const auto rows =
      opt::OptimizerSettings::schema().rows(opt::loadOptimizerSettings(config("optimizer.yaml")));
  const auto it = std::find_if(rows.begin(), rows.end(),
                               [](const FieldRow& r) { return r.key == "time_weight"; });
  ASSERT_NE(it, rows.end());
  EXPECT_EQ(it->unit, "1/s");
  EXPECT_EQ(it->range, ">= 0");
  EXPECT_EQ(it->value, "100");
  EXPECT_FALSE(it->doc.empty());
}

}  // namespace
}  // namespace talon

namespace talon {
namespace {
// The grip force follows from the gripper servo's specification; the randomization ranges
// are the stated perception errors.
TEST(Schema, SimulatorPhysicsComeFromTheFile) {
  const sim::SimSettings s =
      sim::loadSimSettings(std::string(TALON_SOURCE_DIR) + "/config/sim.yaml");
  EXPECT_NEAR(s.gripperForceN(), 0.52 * 0.3 / 0.015, 1e-12);
  EXPECT_EQ(s.perception, sim::Perception::kMocap);
  EXPECT_DOUBLE_EQ(sim::perceptionError(s.perception).offset_m, 0.003);
  EXPECT_DOUBLE_EQ(sim::perceptionError(sim::Perception::kVision).yaw_deg, 15.0);
  EXPECT_DOUBLE_EQ(s.lift_height_m, 0.005);
  const auto rows = sim::SimSettings::schema().rows(s);
  const auto row = [&](const std::string& key) {
    return std::find_if(rows.begin(), rows.end(), [&](const FieldRow& r) { return r.key == key; });
  };
  ASSERT_NE(row("gripper_servo_stall_torque_nm"), rows.end());
  EXPECT_EQ(row("gripper_servo_stall_torque_nm")->unit, "N m");
  ASSERT_NE(row("perception"), rows.end());
  EXPECT_EQ(row("perception")->value, "mocap");
}
}  // namespace
}  // namespace talon

namespace talon {
namespace {

// A choice is read and written by name; a name outside the enum's is a ConfigError listing the
// choices, and the written file reads back to the same value.
TEST(Schema, ChoicesAreReadAndWrittenByName) {
  opt::OptimizerSettings o = opt::loadOptimizerSettings(config("optimizer.yaml"));
  EXPECT_EQ(o.calibration.test, opt::PassTest::kPenalties);
  YamlReader bad = YamlReader::fromString("calibration: {test: jerk}\n", "opt.yaml");
  EXPECT_EQ(test::configErrorOf([&] { opt::OptimizerSettings::schema().read(bad, o); }),
            "opt.yaml: calibration.test must be objective or penalties (got 'jerk')");
  o.calibration.test = opt::PassTest::kObjective;
  const std::string text = opt::OptimizerSettings::schema().yaml(o, "");
  EXPECT_NE(text.find("test: \"objective\""), std::string::npos) << text;
  YamlReader r = YamlReader::fromString(text, "written.yaml");
  opt::OptimizerSettings back;
  opt::OptimizerSettings::schema().read(r, back);
  EXPECT_EQ(back.calibration.test, opt::PassTest::kObjective);
}

}  // namespace
}  // namespace talon
