#include "talon/planner/trajectory_file.h"

#include <gtest/gtest.h>

#include <memory>

#include "temp_dir.h"

#include <filesystem>
#include <fstream>
#include <functional>

#include "talon/core/error.h"
#include "talon/core/file_io.h"

namespace talon::planner {
namespace {

class TrajectoryFileTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    pipeline_ = new Pipeline(Pipeline::load());
    plan_ =
        new PlanResult(pipeline_->plan(pipeline_->sampleCondition(5, 0), *pipeline_->heuristic()));
  }
  static void TearDownTestSuite() {
    delete plan_;
    delete pipeline_;
  }
  void SetUp() override {
    tmp_ = std::make_unique<test::TempDir>();
    dir_ = tmp_->path();
  }
  void TearDown() override { tmp_.reset(); }
  std::string written() {
    const std::string path = (dir_ / "t.json").string();
    writeTrajectoryFile(path, *pipeline_, *plan_);
    return path;
  }
  std::string refusal(const nlohmann::json& j) {
    const std::string path = (dir_ / "edited.json").string();
    writeFileAtomic(path, j.dump());
    try {
      readTrajectoryFile(path, *pipeline_);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::unique_ptr<test::TempDir> tmp_;
  std::filesystem::path dir_;
  static inline Pipeline* pipeline_ = nullptr;
  static inline PlanResult* plan_ = nullptr;
};

TEST_F(TrajectoryFileTest, RoundTrip) {
  const TrajectoryFile f = readTrajectoryFile(written(), *pipeline_);
  EXPECT_EQ((f.z - plan_->optimization.z).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((f.condition.vector() - plan_->condition.vector()).cwiseAbs().maxCoeff(), 0.0);
  const traj::SampledTrajectory s =
      pipeline_->model().sampleTrajectory(plan_->condition, plan_->optimization.z, 100.0);
  ASSERT_EQ(f.reference.size(), s.size());
  EXPECT_GT(s.size(), 100);
  for (int k = 0; k < s.size(); ++k)
    EXPECT_EQ((f.reference.p_b[k] - s.p_b[k]).norm(), 0.0);
  EXPECT_DOUBLE_EQ(f.reference.grasp_time_s, plan_->optimization.grasp_time_s);
}

// z is the source of truth: a file whose z or samples were edited is refused.
TEST_F(TrajectoryFileTest, RefusesEditedFiles) {
  const nlohmann::json j = nlohmann::json::parse(readFile(written()));
  nlohmann::json z_edited = j;
  z_edited["z"][0] = z_edited["z"][0].get<double>() + 0.05;
  EXPECT_NE(refusal(z_edited).find("disagrees with the trajectory of \"z\""), std::string::npos);
  nlohmann::json sample_edited = j;
  sample_edited["samples"]["p_b"][10][2] = 3.0;
  EXPECT_NE(refusal(sample_edited).find("samples.p_b[10] disagrees"), std::string::npos);
  nlohmann::json shorter = j;
  shorter["samples"]["v_b"].erase(shorter["samples"]["v_b"].size() - 1);
  EXPECT_NE(refusal(shorter).find("samples.v_b has"), std::string::npos);
  nlohmann::json old = j;
  old["version"] = 1;
  EXPECT_NE(refusal(old).find("version 1"), std::string::npos);
  nlohmann::json foreign = j;
  foreign.erase("format");
  EXPECT_NE(refusal(foreign).find("not a Talon trajectory file"), std::string::npos);
  nlohmann::json bad_duration = j;
  bad_duration["z"][pipeline_->layout().durationOffset()] = -1.0;
  EXPECT_NE(refusal(bad_duration).find("below the minimum"), std::string::npos);
  nlohmann::json text = j;
  text["z"][3] = "x";
  EXPECT_NE(refusal(text).find("\"z\"[3] is not a number"), std::string::npos);
  EXPECT_EQ(refusal(j), "");
}

// Stop 31 (issue 22, probe silent accepts): every field condition + z give is checked, not
// only the samples a command flies, since plots and scripts read the others; and a key written
// twice (nlohmann keeps the last) is refused. Each of these files used to be read.
TEST_F(TrajectoryFileTest, RefusesEveryEditedDerivedFieldAndRepeatedKeys) {
  const std::string text = readFile(written());
  const nlohmann::json j = nlohmann::json::parse(text);
  const auto edited = [&](const std::function<void(nlohmann::json*)>& edit) {
    nlohmann::json e = j;
    edit(&e);
    return refusal(e);
  };
  EXPECT_NE(edited([](nlohmann::json* e) {
              (*e)["grasp_waypoint"] = 9;
            }).find("\"grasp_waypoint\" is not"),
            std::string::npos);
  EXPECT_NE(edited([](nlohmann::json* e) { (*e)["pieces"] = "6"; }).find("\"pieces\" is not"),
            std::string::npos);
  EXPECT_NE(edited([](nlohmann::json* e) {
              (*e)["start_W"][2] = 5.0;
            }).find("\"start_W\" is not the point"),
            std::string::npos);
  EXPECT_NE(edited([](nlohmann::json* e) {
              (*e)["grasp_point_W"][0] = (*e)["grasp_point_W"][0].get<double>() + 0.1;
            }).find("\"grasp_point_W\" is not the point"),
            std::string::npos);
  EXPECT_NE(edited([](nlohmann::json* e) { (*e)["samples"]["t"].erase(0); }).find("samples.t has"),
            std::string::npos);
  EXPECT_NE(edited([](nlohmann::json* e) {
              (*e)["samples"]["t"][7] = 0.5;
            }).find("samples.t[7] is not the time"),
            std::string::npos);
  // A second "grasp_waypoint" key after the first (the text itself: a json object cannot hold
  // it twice).
  const std::size_t at = text.find("\"grasp_waypoint\"");
  ASSERT_NE(at, std::string::npos);
  const std::string path = (dir_ / "twice.json").string();
  writeFileAtomic(path, text.substr(0, at) + "\"grasp_waypoint\": 9,\n " + text.substr(at));
  try {
    readTrajectoryFile(path, *pipeline_);
    ADD_FAILURE() << "a file with a key twice was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("an object has the same key twice"), std::string::npos)
        << e.what();
  }
}

// Issue 23: a gate plan's file carries the gate of its condition; it reads back, and an edited
// bar, a file without bars or a grasp file read in the gate scene is refused.
TEST(TrajectoryFileGate, CarriesTheConditionsGateAndRefusesAnEditedOne) {
  PlannerFiles files;
  files.scene = std::string(TALON_SOURCE_DIR) + "/config/scenes/gate.yaml";
  files.optimizer = std::string(TALON_SOURCE_DIR) + "/config/gate/optimizer.yaml";
  const Pipeline gate = Pipeline::load(files);
  const PlanResult plan = gate.plan(gate.sampleCondition(5, 0), *gate.heuristic());
  ASSERT_TRUE(plan.passed());
  const test::TempDir tmp;
  const std::string path = tmp.file("gate.json");
  writeTrajectoryFile(path, gate, plan);
  const TrajectoryFile f = readTrajectoryFile(path, gate);
  EXPECT_EQ(f.condition.vector(), plan.condition.vector());
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["task_boxes"].size(), 4u);
  auto refused = [&](const nlohmann::json& edited, const Pipeline& p) {
    const std::string e = tmp.file("edited.json");
    writeFileAtomic(e, edited.dump());
    try {
      readTrajectoryFile(e, p);
    } catch (const InputError& err) {
      return std::string(err.what());
    }
    return std::string();
  };
  nlohmann::json wider = j;
  wider["task_boxes"][2]["half_m"][1] = 0.5;
  EXPECT_NE(refused(wider, gate).find("task_boxes"), std::string::npos);
  nlohmann::json none = j;
  none.erase("task_boxes");
  EXPECT_NE(refused(none, gate).find("task_boxes"), std::string::npos);
  // In the grasp scene the gate's file is another task's.
  EXPECT_NE(refused(j, Pipeline::load()), "");
}

}  // namespace
}  // namespace talon::planner
