// A mission flown (issue 24): a grasp and a place planned with the deployed planners and flown
// in one continuous MuJoCo rollout; a leg planned in its task's frame flies where the world
// wants it; a failing leg stops the mission with its leg and reason.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/paths.h"
#include "talon/mission/mission.h"
#include "talon/mission/run.h"
#include "talon/mission/view.h"
#include "temp_dir.h"

namespace talon::mission {
namespace {

// Collect the Boxes cut to its first @p legs legs.
Mission firstLegs(int legs) {
  Mission m = loadMission(missionPath("collect-the-boxes"));
  m.legs.resize(legs);
  return m;
}

// A copy of @p file with the line holding @p key replaced by @p line.
std::string withLine(const test::TempDir& tmp, const std::string& file, const std::string& key,
                     const std::string& line, const std::string& name) {
  std::string text = readFile(dataPath(file));
  const std::size_t at = text.find(key);
  EXPECT_NE(at, std::string::npos) << key;
  text.replace(at, text.find('\n', at) - at, line);
  return tmp.write(name, text);
}

TEST(MissionFlight, AGraspThenAPlaceOnAFixedSeedPutsTheBoxInsideTheCollectionBox) {
  const Mission m = firstLegs(2);
  std::vector<sim::LogRow> log;
  ObjectPaths paths;
  MissionOptions options;
  options.log = &log;
  options.paths = &paths;
  const MissionReport r = flyMission(m, {}, 1, options);
  ASSERT_EQ(r.legs.size(), 2u);
  EXPECT_TRUE(r.success()) << missionSummary(r);
  EXPECT_EQ(r.failed_leg, -1);
  // The grasp touched within the paper's 4 cm; the box rests upright inside the crate's walls
  // (inner 0.40 x 0.40 m about (1.5, 0)) on its floor, near its target.
  EXPECT_TRUE(r.legs[0].success);
  EXPECT_GE(r.legs[0].offset_m, 0.0);
  EXPECT_LT(r.legs[0].offset_m, 0.04);
  EXPECT_TRUE(r.legs[1].success) << r.legs[1].detail;
  const Vec3 box = r.objects_end_W[0];
  EXPECT_LT(std::abs(box.x() - 1.5), 0.2 - 0.03);
  EXPECT_LT(std::abs(box.y()), 0.2 - 0.03);
  EXPECT_NEAR(box.z(), 0.015 + 0.04, 0.005);
  const Vec3 target = placeTarget(m, 1);
  EXPECT_NEAR((box - target).head<2>().norm(), r.legs[1].offset_m, 1e-6);
  EXPECT_LT(r.legs[1].offset_m, 0.1);
  // The other boxes never moved.
  for (int i = 1; i < 4; ++i)
    EXPECT_LT((r.objects_end_W[i] - m.objects[i].spec.center_W_m).norm(), 1e-3) << i;
  // One continuous flight: the log's times increase across the legs, the second leg starts
  // where the first ended, the platform never jumps between two rows.
  ASSERT_GT(log.size(), 100u);
  for (std::size_t k = 1; k < log.size(); ++k) {
    ASSERT_GT(log[k].t, log[k - 1].t) << k;
    EXPECT_LT((log[k].p_W - log[k - 1].p_W).norm(), 0.1) << k;
  }
  EXPECT_NEAR((r.legs[1].start_W - r.legs[0].end_W).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.legs[1].t_start_s, r.legs[0].t_start_s + r.legs[0].duration_s, 0.05);
  // The document names every leg with its kind, success, offset, planning time and calls.
  const nlohmann::ordered_json j = missionJson(r);
  EXPECT_EQ(j["legs"].size(), 2u);
  EXPECT_EQ(j["legs"][1]["kind"], "place");
  EXPECT_EQ(j["legs"][1]["failure"], "none");
  EXPECT_GT(j["legs"][0]["planning_ms"].get<double>(), 0.0);
  EXPECT_GE(j["legs"][0]["calls"].get<int>(), 1);
  EXPECT_TRUE(j["success"].get<bool>());
  // The viewer's data: each object's centre at every logged instant, ending where it ended;
  // the legs' time spans tile the flight.
  ASSERT_EQ(paths.t.size(), log.size());
  for (std::size_t k = 0; k < log.size(); ++k)
    ASSERT_NEAR(paths.t[k], log[k].t, 1e-9) << k;
  const nlohmann::ordered_json view =
      missionViewData(robot::RobotParams{}, m, r, log, paths, "test");
  ASSERT_EQ(view["objects"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& centres = view["objects"][i]["centres"];
    ASSERT_EQ(centres.size(), log.size());
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(centres.back()[k].get<double>(), r.objects_end_W[i][k], 1e-9);
  }
  EXPECT_EQ(view["legs"].size(), 2u);
  EXPECT_NEAR(view["legs"][1]["t_start"].get<double>(), r.legs[1].t_start_s, 1e-12);
  EXPECT_EQ(view["flown"]["t"].size(), log.size());
}

TEST(MissionFlight, ABoxAtRestOnTheCrateFloorStaysThere) {
  // Seed 21: box_3, placed and at rest on the crate's floor, got a phantom deep contact from
  // MuJoCo 2.2.2's box-box collider (google-deepmind/mujoco#3476) 0.9 s after its release and
  // shot 5 m up with nothing near it; the simulator's collider drops contacts outside the boxes.
  const Mission m = firstLegs(6);
  const MissionReport r = flyMission(m, {}, 21);
  EXPECT_TRUE(r.success()) << missionSummary(r);
  for (int i : {0, 1, 2})
    EXPECT_NEAR(r.objects_end_W[i].z(), 0.015 + 0.04, 0.005) << i;
}

TEST(MissionFlight, ALegPlannedInItsTasksFrameFliesWhereTheWorldWantsIt) {
  // The leg's scene moved to its task's frame and back is the leg's scene; a condition is the
  // same in both frames; a flown grasp's first reference sample is the mission's start.
  const Mission m = firstLegs(2);
  const scene::Scene grasp = scene::loadScene(dataPath("config/scenes/grasp.yaml"));
  const scene::Scene place = scene::loadScene(dataPath("config/scenes/place.yaml"));
  const scene::Scene leg = legScene(m, 0, grasp, place);
  const Vec3 shift = grasp.keyPoint() - leg.keyPoint();
  EXPECT_GT(shift.norm(), 1.0);  // box_1's table is not the grasp scene's
  const scene::Scene there = scene::translated(leg, shift);
  EXPECT_NEAR((there.keyPoint() - grasp.keyPoint()).norm(), 0.0, 1e-12);
  const scene::Scene back = scene::translated(there, -shift);
  EXPECT_NEAR((back.keyPoint() - leg.keyPoint()).norm(), 0.0, 1e-12);
  ASSERT_EQ(back.tables.size(), leg.tables.size());
  for (std::size_t i = 0; i < leg.tables.size(); ++i)
    EXPECT_NEAR((back.tables[i].center_W_m - leg.tables[i].center_W_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR(back.ground_z_m, leg.ground_z_m, 1e-12);
  for (const Vec3& w : {m.start_W_m, Vec3(0.3, -0.2, 1.4)}) {
    EXPECT_NEAR((there.worldToLocal(w + shift) - leg.worldToLocal(w)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((leg.localToWorld(there.worldToLocal(w + shift)) - w).norm(), 0.0, 1e-12);
  }
  // A clearance is the same fact in both frames.
  const Vec3 p(0.1, 1.2, 0.9);
  EXPECT_NEAR(there.clearance(p + shift), leg.clearance(p), 1e-12);
}

TEST(MissionFlight, AFailingLegStopsTheMissionNamingTheLegAndWhy) {
  const test::TempDir tmp;
  // A placement judged to 1 mm: the place leg flies and fails; nothing after it is planned.
  MissionFiles strict;
  strict.place.planner.scene =
      withLine(tmp, "config/scenes/place.yaml", "tolerance_m:", "tolerance_m: 0.001", "place.yaml");
  const MissionReport r = flyMission(firstLegs(4), strict, 1);
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.failed_leg, 1);
  ASSERT_EQ(r.legs.size(), 2u);
  EXPECT_TRUE(r.legs[0].success);
  EXPECT_EQ(r.legs[1].failure, "misplaced");
  EXPECT_TRUE(std::regex_search(r.legs[1].detail, std::regex("tolerance 0.001 m")))
      << r.legs[1].detail;
  EXPECT_EQ(r.legsSucceeded(), 1);
  const nlohmann::ordered_json j = missionJson(r);
  EXPECT_EQ(j["failed_leg"], 2);
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_NE(missionSummary(r).find("stopped at leg 2"), std::string::npos);
  // No plan passes a tau_J of 1e-6: the first leg is not planned, nothing is flown.
  MissionFiles hopeless;
  hopeless.grasp.planner.optimizer =
      withLine(tmp, "config/optimizer.yaml", "tau_J:", "tau_J: 0.000001", "optimizer.yaml");
  const MissionReport n = flyMission(firstLegs(2), hopeless, 1);
  EXPECT_EQ(n.failed_leg, 0);
  ASSERT_EQ(n.legs.size(), 1u);
  EXPECT_EQ(n.legs[0].failure, "not_planned");
  EXPECT_FALSE(n.legs[0].flown);
  EXPECT_TRUE(std::regex_search(n.legs[0].detail, std::regex("above tau_J"))) << n.legs[0].detail;
  EXPECT_EQ(n.flight_s, 0.0);
  // A place scene that is no place: refused before anything flies.
  MissionFiles wrong;
  wrong.place.planner.scene = dataPath("config/scenes/grasp.yaml");
  EXPECT_THROW(flyMission(firstLegs(2), wrong, 1), InputError);
}

}  // namespace
}  // namespace talon::mission
