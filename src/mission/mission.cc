#include "talon/mission/mission.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/paths.h"
#include "talon/core/rng.h"

namespace talon::mission {

namespace {

int findTable(const Mission& m, const std::string& name) {
  for (std::size_t i = 0; i < m.tables.size(); ++i)
    if (m.tables[i].name == name) return static_cast<int>(i);
  return -1;
}

int findObject(const Mission& m, const std::string& name) {
  for (std::size_t i = 0; i < m.objects.size(); ++i)
    if (m.objects[i].name == name) return static_cast<int>(i);
  return -1;
}

// The centre of a box of height @p height resting on the top of @p table, offset by @p offset.
Vec3 restingOn(const scene::Primitive& table, const Vec2& offset, double height) {
  return Vec3(table.center_W_m.x() + offset.x(), table.center_W_m.y() + offset.y(),
              table.topZ() + 0.5 * height);
}

// Where every object rests before leg @p leg, and which one is carried then (-1: none).
std::vector<Vec3> statesBefore(const Mission& m, int leg, int* carried) {
  std::vector<Vec3> at;
  for (const MissionObject& o : m.objects)
    at.push_back(o.spec.center_W_m);
  *carried = -1;
  for (int k = 0; k < leg; ++k) {
    const int i = findObject(m, m.legs[k].object);
    if (m.legs[k].kind == LegKind::kGrasp) {
      *carried = i;
    } else {
      at[i] = placeTarget(m, k);
      *carried = -1;
    }
  }
  return at;
}

}  // namespace

std::vector<Vec3> restingCentres(const Mission& mission, int leg) {
  int carried = -1;
  return statesBefore(mission, leg, &carried);
}

Vec3 placeTarget(const Mission& mission, int leg) {
  const Leg& l = mission.legs.at(leg);
  TALON_DEMAND(l.kind == LegKind::kPlace, "placeTarget: not a place leg");
  const int t = findTable(mission, l.table);
  const int o = findObject(mission, l.object);
  TALON_DEMAND(t >= 0 && o >= 0, "placeTarget: unknown table or object");
  return restingOn(mission.tables[t], l.offset_m, mission.objects[o].spec.size_m.z());
}

scene::Scene withWorld(const Mission& mission, scene::Scene base) {
  base.name = mission.name;
  base.source = mission.source;
  base.ground_z_m = mission.ground_z_m;
  base.tables = mission.tables;
  base.obstacles = mission.obstacles;
  return base;
}

scene::Scene legScene(const Mission& mission, int leg, const scene::Scene& grasp,
                      const scene::Scene& place) {
  return legScene(mission, leg, grasp, place, restingCentres(mission, leg));
}

scene::Scene legScene(const Mission& mission, int leg, const scene::Scene& grasp,
                      const scene::Scene& place, const std::vector<Vec3>& centres) {
  const Leg& l = mission.legs.at(leg);
  TALON_DEMAND(centres.size() == mission.objects.size(), "legScene: one centre per object");
  scene::Scene s = withWorld(mission, l.kind == LegKind::kGrasp ? grasp : place);
  s.name = fmt::format("{} leg {} ({} {})", mission.name, leg + 1, enumName(l.kind), l.object);
  const int self = findObject(mission, l.object);
  for (std::size_t i = 0; i < mission.objects.size(); ++i)
    if (static_cast<int>(i) != self)
      s.obstacles.push_back(scene::Primitive::box(centres[i], mission.objects[i].spec.size_m,
                                                  mission.objects[i].name));
  s.object = mission.objects[self].spec;
  s.object.center_W_m = l.kind == LegKind::kGrasp ? centres[self] : placeTarget(mission, leg);
  return s;
}

Vec3 legEnd(const Mission& mission, const std::vector<scene::Scene>& scenes, int leg) {
  TALON_DEMAND(static_cast<int>(scenes.size()) == static_cast<int>(mission.legs.size()),
               "legEnd: one scene per leg");
  const Vec3 here = scenes[leg].keyPoint();
  if (leg + 1 >= static_cast<int>(mission.legs.size()))
    return here + Vec3(mission.final_distance_m, 0.0, mission.final_height_m);
  // The next leg's staging point: behind its key point (azimuth from -x, within its start
  // azimuth less a margin), at a distance inside its start range and inside this leg's end
  // range from this leg's key point (less a margin), the nearest such to staging_distance_m
  // turned toward this leg's key point. A grid of 0.05 m and 1 deg.
  const scene::ConditionRanges& next = scenes[leg + 1].conditions;
  const scene::ConditionRanges& self = scenes[leg].conditions;
  const Vec3 key = scenes[leg + 1].keyPoint();
  const Vec3 back = here - key;
  const double limit = std::max(0.0, next.start_azimuth_deg - kAzimuthMarginDeg);
  const double toward = rad2deg(std::atan2(back.y(), -back.x()));
  const auto point = [&](double d, double azimuth_deg) {
    const double a = deg2rad(azimuth_deg);
    return Vec3(key.x() - d * std::cos(a), key.y() + d * std::sin(a),
                key.z() + mission.staging_height_m);
  };
  Vec3 best = point(mission.staging_distance_m, std::clamp(toward, -limit, limit));
  double best_cost = std::numeric_limits<double>::infinity();
  for (double d = next.start_distance_min_m + kStagingMarginM;
       d <= next.start_distance_max_m - kStagingMarginM + 1e-9; d += 0.05)
    for (double a = -limit; a <= limit + 1e-9; a += 1.0) {
      const Vec3 p = point(d, a);
      const double e = (p - here).head<2>().norm();
      if (e < self.end_distance_min_m + kStagingMarginM ||
          e > self.end_distance_max_m - kStagingMarginM)
        continue;
      const double cost =
          std::abs(d - mission.staging_distance_m) +
          kStagingTurnCostM * deg2rad(std::abs(a - std::clamp(toward, -limit, limit)));
      if (cost < best_cost) {
        best_cost = cost;
        best = p;
      }
    }
  return best;
}

Vec3 legStart(const Mission& mission, const std::vector<scene::Scene>& scenes, int leg) {
  return leg == 0 ? mission.start_W_m : legEnd(mission, scenes, leg - 1);
}

Mission loadMission(const std::string& path) {
  YamlReader reader = YamlReader::fromFile(path);
  Mission m;
  m.source = path;
  reader.read("name", m.name);
  reader.read("ground_z_m", m.ground_z_m);
  reader.read("start_W_m", m.start_W_m);
  reader.read("staging_distance_m", m.staging_distance_m);
  reader.read("staging_height_m", m.staging_height_m);
  reader.read("final_distance_m", m.final_distance_m);
  reader.read("final_height_m", m.final_height_m);
  m.tables = scene::readTables(reader, path);
  m.obstacles = scene::readPrimitives(reader, "obstacles");
  auto fail = [&](const std::string& where, const std::string& why) {
    return ConfigError(fmt::format("{}: {}: {}", path, where, why));
  };
  std::set<std::string> names;
  for (std::size_t i = 0; i < m.tables.size(); ++i) {
    const scene::Primitive& t = m.tables[i];
    if (t.name.empty()) throw fail(fmt::format("tables[{}]", i), "a table needs a name");
    if (!names.insert(t.name).second)
      throw fail(fmt::format("tables[{}]", i), fmt::format("a second table named '{}'", t.name));
  }
  // The trees' names are the tables' namespace too (a leg's error names either).
  for (std::size_t i = 0; i < m.obstacles.size(); ++i)
    if (!m.obstacles[i].name.empty() && !names.insert(m.obstacles[i].name).second)
      throw fail(fmt::format("obstacles[{}]", i),
                 fmt::format("the name '{}' is taken", m.obstacles[i].name));
  for (YamlReader& item : reader.list("objects")) {
    MissionObject o;
    item.read("name", o.name);
    item.read("on", o.table);
    std::vector<double> offset = {0.0, 0.0};
    item.read("offset_m", offset);
    item.read("size_m", o.spec.size_m);
    item.read("mass_kg", o.spec.mass_kg);
    item.read("friction", o.spec.friction);
    item.finish();
    const std::string where = fmt::format("objects[{}]", m.objects.size());
    if (o.name.empty()) throw fail(where, "an object needs a name");
    if (!names.insert(o.name).second)
      throw fail(where, fmt::format("the name '{}' is taken", o.name));
    if (offset.size() != 2 || !std::isfinite(offset[0]) || !std::isfinite(offset[1]))
      throw fail(where + ".offset_m", "two finite numbers (x, y)");
    o.offset_m = Vec2(offset[0], offset[1]);
    const int t = findTable(m, o.table);
    if (t < 0) throw fail(where + ".on", fmt::format("no table named '{}'", o.table));
    if (!(o.spec.size_m.minCoeff() > 0.0) || !o.spec.size_m.allFinite())
      throw fail(where + ".size_m", "positive, finite sizes");
    if (!(o.spec.mass_kg > 0.0) || !std::isfinite(o.spec.mass_kg))
      throw fail(where + ".mass_kg", "a positive, finite mass");
    o.spec.center_W_m = restingOn(m.tables[t], o.offset_m, o.spec.size_m.z());
    m.objects.push_back(o);
  }
  // Cycle Grasp: the legs drawn from a seed instead of listed. In each cycle an object moves
  // from an occupied table of the cycle's tables to an empty one chosen at random (the paper's
  // "an object is moved from an occupied table to a randomly selected empty table").
  if (reader.has("cycles")) {
    if (reader.has("legs")) throw fail("cycles", "give legs or cycles, not both");
    YamlReader c = reader.child("cycles");
    int count = 0;
    std::uint64_t seed = 0;
    std::vector<std::string> tables;
    c.read("count", count);
    c.read("seed", seed);
    for (YamlReader& t : c.list("tables")) {
      std::string name;
      t.read("name", name);
      t.finish();
      if (findTable(m, name) < 0)
        throw fail("cycles.tables", fmt::format("no table named '{}'", name));
      tables.push_back(name);
    }
    c.finish();
    if (count < 1 || count > 1000) throw fail("cycles.count", "an integer in [1, 1000]");
    std::vector<int> on(tables.size(), -1);  // the object on each cycle table (-1: empty)
    for (std::size_t i = 0; i < m.objects.size(); ++i) {
      const auto it = std::find(tables.begin(), tables.end(), m.objects[i].table);
      if (it == tables.end())
        throw fail("cycles.tables", fmt::format("'{}' rests on '{}', not a cycle table",
                                                m.objects[i].name, m.objects[i].table));
      on[it - tables.begin()] = static_cast<int>(i);
    }
    std::vector<int> occupied, empty;
    for (int cycle = 0; cycle < count; ++cycle) {
      occupied.clear();
      empty.clear();
      for (std::size_t t = 0; t < tables.size(); ++t)
        (on[t] >= 0 ? occupied : empty).push_back(static_cast<int>(t));
      if (occupied.empty() || empty.empty())
        throw fail("cycles", "the cycle tables need an object and an empty table");
      Rng rng = Rng::forStream(seed, static_cast<std::uint64_t>(cycle));
      const int from = occupied[rng.index(occupied.size())];
      const int to = empty[rng.index(empty.size())];
      const std::string object = m.objects[on[from]].name;
      m.legs.push_back({LegKind::kGrasp, object, "", Vec2::Zero()});
      m.legs.push_back({LegKind::kPlace, object, tables[to], Vec2::Zero()});
      on[to] = on[from];
      on[from] = -1;
    }
  }
  for (YamlReader& item : reader.list("legs")) {
    Leg l;
    const std::string where = fmt::format("legs[{}]", m.legs.size());
    const bool grasp = item.has("grasp"), place = item.has("place");
    if (grasp == place) throw fail(where, "name one of grasp: OBJECT or place: OBJECT");
    l.kind = grasp ? LegKind::kGrasp : LegKind::kPlace;
    item.read(grasp ? "grasp" : "place", l.object);
    std::vector<double> offset = {0.0, 0.0};
    if (place) {
      item.read("on", l.table);
      item.read("offset_m", offset);
    }
    item.finish();
    if (offset.size() != 2 || !std::isfinite(offset[0]) || !std::isfinite(offset[1]))
      throw fail(where + ".offset_m", "two finite numbers (x, y)");
    l.offset_m = Vec2(offset[0], offset[1]);
    if (findObject(m, l.object) < 0)
      throw fail(where, fmt::format("no object named '{}'", l.object));
    if (place && findTable(m, l.table) < 0)
      throw fail(where + ".on", fmt::format("no table named '{}'", l.table));
    m.legs.push_back(l);
  }
  reader.finish();
  if (m.legs.empty()) throw fail("legs", "a mission has at least one leg");
  if (!m.start_W_m.allFinite()) throw fail("start_W_m", "must be finite");
  for (const double v :
       {m.staging_distance_m, m.staging_height_m, m.final_distance_m, m.final_height_m})
    if (!std::isfinite(v)) throw fail("staging", "the staging distances must be finite");
  if (!(m.staging_distance_m > 0.0)) throw fail("staging_distance_m", "must be positive");
  if (!(m.final_distance_m > 0.0)) throw fail("final_distance_m", "must be positive");

  // The legs in order: a grasp while nothing is carried, a place of the carried object.
  int carried = -1;
  for (std::size_t k = 0; k < m.legs.size(); ++k) {
    const Leg& l = m.legs[k];
    const int i = findObject(m, l.object);
    const std::string where = fmt::format("legs[{}]", k);
    if (l.kind == LegKind::kGrasp && carried >= 0)
      throw fail(where,
                 fmt::format("grasps '{}' while carrying '{}'", l.object, m.objects[carried].name));
    if (l.kind == LegKind::kPlace && carried != i)
      throw fail(where, carried < 0 ? fmt::format("places '{}', which is not carried", l.object)
                                    : fmt::format("places '{}' while carrying '{}'", l.object,
                                                  m.objects[carried].name));
    carried = l.kind == LegKind::kGrasp ? i : -1;
  }

  // Every leg's scene is a valid scene (the objects rest where they should, none inside a
  // table), and a place's target is clear of the obstacles and the other objects.
  const scene::Scene grasp = scene::loadScene(dataPath("config/scenes/grasp.yaml"));
  const scene::Scene place = scene::loadScene(dataPath("config/scenes/place.yaml"));
  for (std::size_t k = 0; k < m.legs.size(); ++k) {
    const std::string where =
        fmt::format("legs[{}] ({} {})", k, enumName(m.legs[k].kind), m.legs[k].object);
    const scene::Scene s = legScene(m, static_cast<int>(k), grasp, place);
    try {
      s.validate();
    } catch (const ConfigError& e) {
      throw fail(where, e.what());
    }
    const scene::Primitive box = s.objectPrimitive();
    for (const scene::Primitive& o : s.obstacles) {
      // Touching obstacles: the box's corners and centre against each one (boxes, cylinders,
      // spheres; enough for a placement that lands in a tree or on another object).
      const Vec3& half = box.half_extents_m;
      bool inside = o.signedDistance(box.center_W_m) < 0.0;
      for (int c = 0; c < 8 && !inside; ++c) {
        const Vec3 corner =
            box.center_W_m + Vec3(c & 1 ? half.x() : -half.x(), c & 2 ? half.y() : -half.y(),
                                  c & 4 ? half.z() : -half.z());
        inside = o.signedDistance(corner) < 0.0;
      }
      if (inside)
        throw fail(where,
                   fmt::format("its {} at ({:.3f}, {:.3f}, {:.3f}) m is inside '{}'",
                               m.legs[k].kind == LegKind::kPlace ? "target" : "object",
                               box.center_W_m.x(), box.center_W_m.y(), box.center_W_m.z(), o.name));
    }
  }
  // The start: the platform clear of the world.
  const scene::Scene world = withWorld(m);
  constexpr double kStartClearanceM = 0.3;  // the platform's sphere (0.25 m) and a margin
  if (world.clearance(m.start_W_m) < kStartClearanceM ||
      m.start_W_m.z() < m.ground_z_m + kStartClearanceM)
    throw fail("start_W_m", fmt::format("the start is within {} m of a table, an obstacle or "
                                        "the ground",
                                        kStartClearanceM));
  // Every leg reachable: its start and end inside the local range its prior learned.
  std::vector<scene::Scene> scenes;
  for (std::size_t k = 0; k < m.legs.size(); ++k)
    scenes.push_back(legScene(m, static_cast<int>(k), grasp, place));
  for (std::size_t k = 0; k < m.legs.size(); ++k) {
    const int leg = static_cast<int>(k);
    const scene::Scene& s = scenes[k];
    scene::Condition c;
    c.start_local_m = s.worldToLocal(legStart(m, scenes, leg));
    c.end_local_m = s.worldToLocal(legEnd(m, scenes, leg));
    if (const std::string why = scene::conditionRangeProblem(s.conditions, c); !why.empty())
      throw fail(fmt::format("legs[{}] ({} {})", k, enumName(m.legs[k].kind), m.legs[k].object),
                 "unreachable from the leg before: " + why +
                     " (the priors learned only that range; move the tables closer or add a "
                     "leg between)");
  }
  return m;
}

std::string missionPath(const std::string& name) {
  return dataPath(fmt::format("config/missions/{}.yaml", name));
}

}  // namespace talon::mission
