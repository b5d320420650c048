// The mission file (issue 24): its legs' scenes, where each leg ends, the world/local transform
// of a leg's condition, and clear errors for bad missions.
#include "talon/mission/mission.h"

#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>

#include "talon/core/error.h"
#include "talon/core/paths.h"
#include "temp_dir.h"

namespace talon::mission {
namespace {

struct Bases {
  scene::Scene grasp = scene::loadScene(dataPath("config/scenes/grasp.yaml"));
  scene::Scene place = scene::loadScene(dataPath("config/scenes/place.yaml"));
};

TEST(Mission, CollectTheBoxesLegsSeeTheWorldAsTheEarlierLegsLeftIt) {
  const Mission m = loadMission(missionPath("collect-the-boxes"));
  const Bases b;
  ASSERT_EQ(m.legs.size(), 8u);
  ASSERT_EQ(m.objects.size(), 4u);
  EXPECT_NEAR(m.objects[0].spec.mass_kg, 0.2652, 1e-12);
  // Leg 1 grasps box_1 where it rests on table_a; the other boxes and the trees are obstacles.
  const scene::Scene g = legScene(m, 0, b.grasp, b.place);
  EXPECT_EQ(g.task, scene::TaskKind::kGrasp);
  EXPECT_NEAR(g.object.center_W_m.z(), 0.75 + 0.04, 1e-12);
  EXPECT_NEAR(g.object.center_W_m.y(), 1.5, 1e-12);
  EXPECT_EQ(g.obstacles.size(), 4u + 3u);
  EXPECT_EQ(g.tables.size(), m.tables.size());
  // Leg 2 places it on the collection box's floor at its offset: the release point above it.
  const scene::Scene p = legScene(m, 1, b.grasp, b.place);
  EXPECT_EQ(p.task, scene::TaskKind::kPlace);
  const Vec3 target = placeTarget(m, 1);
  EXPECT_NEAR(target.x(), 1.5 - 0.09, 1e-12);
  EXPECT_NEAR(target.z(), 0.015 + 0.04, 1e-12);
  EXPECT_NEAR((p.keyPoint() - target).z(), 0.04 - b.place.grasp.depth_m + b.place.place.drop_m,
              1e-12);
  // Leg 4 (placing box_2) sees box_1 where leg 2 left it.
  const scene::Scene p2 = legScene(m, 3, b.grasp, b.place);
  bool found = false;
  for (const scene::Primitive& o : p2.obstacles)
    if (o.name == "box_1") {
      found = true;
      EXPECT_NEAR((o.center_W_m - target).norm(), 0.0, 1e-12);
    }
  EXPECT_TRUE(found);
  EXPECT_EQ(restingCentres(m, 0)[0], m.objects[0].spec.center_W_m);
  EXPECT_EQ(restingCentres(m, 2)[0], target);
}

TEST(Mission, ALegEndsAtTheNextLegsStagingPointAndTheTransformRoundTrips) {
  const Mission m = loadMission(missionPath("collect-the-boxes"));
  const Bases b;
  std::vector<scene::Scene> scenes;
  for (std::size_t k = 0; k < m.legs.size(); ++k)
    scenes.push_back(legScene(m, static_cast<int>(k), b.grasp, b.place));
  for (std::size_t k = 0; k < m.legs.size(); ++k) {
    const Vec3 end = legEnd(m, scenes, static_cast<int>(k));
    if (k + 1 == m.legs.size()) {
      const Vec3 expected = scenes[k].keyPoint() + Vec3(m.final_distance_m, 0.0, m.final_height_m);
      EXPECT_NEAR((end - expected).norm(), 0.0, 1e-12);
    } else {
      // The next leg starts where this one ends: staging_height_m above its key point, behind
      // it, within its start azimuth less the margin and both legs' distances less theirs.
      const Vec3 local = scenes[k + 1].worldToLocal(end);
      EXPECT_NEAR(local.z(), m.staging_height_m, 1e-12);
      EXPECT_LT(local.x(), 0.0);
      const scene::ConditionRanges& r = scenes[k + 1].conditions;
      EXPECT_LE(std::abs(rad2deg(std::atan2(local.y(), -local.x()))),
                r.start_azimuth_deg - kAzimuthMarginDeg + 1e-9);
      EXPECT_GE(local.head<2>().norm(), r.start_distance_min_m + kStagingMarginM - 1e-9);
      EXPECT_LE(local.head<2>().norm(), r.start_distance_max_m - kStagingMarginM + 1e-9);
      const double e = (end - scenes[k].keyPoint()).head<2>().norm();
      EXPECT_GE(e, scenes[k].conditions.end_distance_min_m + kStagingMarginM - 1e-9);
      EXPECT_LE(e, scenes[k].conditions.end_distance_max_m - kStagingMarginM + 1e-9);
    }
    // World -> local -> world, both ways, for the leg's start and end.
    const Vec3 start = k == 0 ? m.start_W_m : legEnd(m, scenes, static_cast<int>(k) - 1);
    for (const Vec3& w : {start, end}) {
      EXPECT_NEAR((scenes[k].localToWorld(scenes[k].worldToLocal(w)) - w).norm(), 0.0, 1e-12);
      const Vec3 l = scenes[k].worldToLocal(w);
      EXPECT_NEAR((scenes[k].worldToLocal(scenes[k].localToWorld(l)) - l).norm(), 0.0, 1e-12);
      EXPECT_NEAR((l + scenes[k].keyPoint() - w).norm(), 0.0, 1e-12);
    }
  }
}

TEST(Mission, CycleGraspMovesAnObjectToAnEmptyTableEachCycleFromItsSeed) {
  const Mission m = loadMission(missionPath("cycle-grasp"));
  ASSERT_EQ(m.legs.size(), 12u);  // six cycles of a grasp and a place
  const Bases b;
  std::map<std::string, std::string> table_of;  // where each object rests
  for (const MissionObject& o : m.objects)
    table_of[o.name] = o.table;
  for (std::size_t k = 0; k < m.legs.size(); k += 2) {
    const Leg& grasp = m.legs[k];
    const Leg& place = m.legs[k + 1];
    EXPECT_EQ(grasp.kind, LegKind::kGrasp);
    EXPECT_EQ(place.kind, LegKind::kPlace);
    EXPECT_EQ(grasp.object, place.object);
    for (const auto& [name, table] : table_of)
      EXPECT_NE(table, place.table) << "cycle " << k / 2 << " places onto an occupied table";
    table_of[place.object] = place.table;
    // The place's scene has the target on the top of its table.
    const scene::Scene s = legScene(m, static_cast<int>(k + 1), b.grasp, b.place);
    EXPECT_NEAR(s.object.center_W_m.z(), 0.75 + 0.04, 1e-12);
  }
  // The same seed draws the same cycles; the cycles are not all the same move.
  const Mission again = loadMission(missionPath("cycle-grasp"));
  std::set<std::string> targets;
  for (std::size_t k = 0; k < m.legs.size(); ++k) {
    EXPECT_EQ(m.legs[k].object, again.legs[k].object);
    EXPECT_EQ(m.legs[k].table, again.legs[k].table);
    if (m.legs[k].kind == LegKind::kPlace) targets.insert(m.legs[k].table);
  }
  EXPECT_GE(targets.size(), 2u);
}

TEST(Mission, BadMissionsAreRefusedNamingTheLeg) {
  const test::TempDir tmp;
  const std::string good =
      "name: m\nstart_W_m: [-2.0, 0.0, 1.2]\n"
      "tables:\n"
      "  - {name: t1, type: box, center_W_m: [0.0, 1.5, 0.375], size_m: [0.6, 0.6, 0.75]}\n"
      "  - {name: t2, type: box, center_W_m: [0.0, -1.5, 0.375], size_m: [0.6, 0.6, 0.75]}\n"
      "  - {name: far, type: box, center_W_m: [6.0, 0.0, 0.375], size_m: [0.6, 0.6, 0.75]}\n"
      "obstacles:\n"
      "  - {name: tree, type: cylinder, center_W_m: [2.0, 0.0, 1.25], radius_m: 0.1, "
      "height_m: 2.5}\n"
      "objects:\n"
      "  - {name: a, on: t1, size_m: [0.06, 0.06, 0.08], mass_kg: 0.3}\n"
      "  - {name: b, on: t2, size_m: [0.06, 0.06, 0.08], mass_kg: 0.3}\n";
  const Mission ok = loadMission(tmp.write(
      "ok.yaml", good + "legs:\n  - {grasp: a}\n  - {place: a, on: t2, offset_m: [0.2, 0.0]}\n"));
  EXPECT_EQ(ok.legs.size(), 2u);
  const struct {
    const char* legs;
    const char* error;  // a regular expression the message must match
  } cases[] = {
      {"legs:\n  - {grasp: z}\n", R"(legs\[0\]: no object named 'z')"},
      {"legs:\n  - {place: a, on: t2}\n", R"(legs\[0\]: places 'a', which is not carried)"},
      {"legs:\n  - {grasp: a}\n  - {grasp: b}\n", R"(legs\[1\]: grasps 'b' while carrying 'a')"},
      {"legs:\n  - {grasp: a}\n  - {place: b, on: t2}\n",
       R"(legs\[1\]: places 'b' while carrying 'a')"},
      {"legs:\n  - {grasp: a}\n  - {place: a, on: t9}\n", R"(legs\[1\]\.on: no table named 't9')"},
      // onto the other box
      {"legs:\n  - {grasp: a}\n  - {place: a, on: t2}\n",
       R"(legs\[1\] \(place a\): its target .* is inside 'b')"},
      // off the table's top: it would not rest there
      {"legs:\n  - {grasp: a}\n  - {place: a, on: t2, offset_m: [0.5, 0.0]}\n",
       R"(legs\[1\] \(place a\): .*does not rest)"},
      {"legs:\n  - {grasp: a, on: t2}\n", R"(legs\[0\])"},
      {"legs:\n  - {grasp: a, place: a}\n", R"(legs\[0\]: name one of grasp)"},
      {"legs: []\n", R"(legs: a mission has at least one leg)"},
      // a table 6 m away: beyond the 2.5 m the priors learned for a leg
      {"legs:\n  - {grasp: a}\n  - {place: a, on: far}\n",
       R"(legs\[0\] \(grasp a\): unreachable from the leg before: its end is .* from the key point)"},
  };
  for (const auto& c : cases) {
    const std::string path = tmp.write("bad.yaml", good + c.legs);
    try {
      loadMission(path);
      ADD_FAILURE() << "accepted: " << c.legs;
    } catch (const ConfigError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(c.error))) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  // A start inside a table; two objects of the same name; an object on a missing table.
  const std::string legs = "legs:\n  - {grasp: a}\n";
  std::string inside = good;
  inside.replace(inside.find("[-2.0, 0.0, 1.2]"), 16, "[0.0, 1.5, 0.5]");
  EXPECT_THROW(loadMission(tmp.write("s.yaml", inside + legs)), ConfigError);
  EXPECT_THROW(loadMission(tmp.write(
                   "d.yaml", good + "  - {name: a, on: t1, size_m: [0.06, 0.06, 0.08]}\n" + legs)),
               ConfigError);
  EXPECT_THROW(loadMission(tmp.write(
                   "t.yaml", good + "  - {name: c, on: t7, size_m: [0.06, 0.06, 0.08]}\n" + legs)),
               ConfigError);
  EXPECT_THROW(loadMission(tmp.file("absent.yaml")), InputError);
  // Cycles: not beside listed legs; only over named tables holding every object.
  const std::string cycles = "cycles: {count: 2, seed: 1, tables: [{name: t1}, {name: t2}]}\n";
  EXPECT_THROW(loadMission(tmp.write("c1.yaml", good + cycles + legs)), ConfigError);
  EXPECT_THROW(loadMission(tmp.write("c2.yaml",
                                     good + "cycles: {count: 2, seed: 1, tables: [{name: t9}]}\n")),
               ConfigError);
  // Two objects on two tables: no empty table to move to.
  EXPECT_THROW(loadMission(tmp.write("c3.yaml", good + cycles)), ConfigError);
}

}  // namespace
}  // namespace talon::mission
