#include "talon/scene/scene.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/paths.h"

namespace talon::scene {

Scene Scene::defaultScene() {
  Scene s;
  s.tables.push_back(Primitive::box(Vec3(0.0, 0.0, 0.375), Vec3(0.6, 0.6, 0.75), "table"));
  return s;
}

Vec3 Scene::graspPoint() const {
  const double drop = task == TaskKind::kPlace ? place.drop_m : 0.0;
  return object.center_W_m - Vec3(grasp.held_offset_m.x(), grasp.held_offset_m.y(), 0.0) +
         Vec3(0.0, 0.0, 0.5 * object.size_m.z() - grasp.depth_m + drop);
}

Vec3 Scene::objectVelocity(const Condition& c) const {
  if (task != TaskKind::kMoving || c.task.size() != 2) return Vec3::Zero();
  return Vec3(c.task[0], c.task[1], 0.0);
}

Vec3 Scene::graspPointAt(const Condition& c, double t_s) const {
  return graspPoint() + c.object_shift_m + t_s * objectVelocity(c);
}

double Scene::supportAbove(double table_top_z) const {
  return table_top_z + (task == TaskKind::kMoving ? motion.cart_size_m.z() : 0.0);
}

Vec3 Scene::keyPoint() const {
  switch (task) {
    case TaskKind::kGate:
      return gate.center_W_m;
    case TaskKind::kThrow:
      return basket.center_W_m;
    case TaskKind::kGrasp:
    case TaskKind::kPlace:
    case TaskKind::kMoving:
      break;
  }
  return graspPoint();
}

BasketPose Scene::basketPose(const Condition& c) const {
  TALON_DEMAND(task == TaskKind::kThrow && c.task.size() == 2,
               "Scene::basketPose: not a throw condition");
  return scene::basketPose(basket, c.task[0], c.task[1]);
}

std::pair<Vec3, double> Scene::taskBoxesBound() const {
  switch (task) {
    case TaskKind::kGate:
      return {gate.center_W_m,
              std::hypot(0.5 * gate.opening_width_m + gate.bar_width_m,
                         0.5 * gate.opening_height_m + gate.bar_width_m, 0.5 * gate.bar_depth_m)};
    case TaskKind::kThrow: {
      const double out = 0.5 * basket.inner_m + basket.wall_m;
      const double half_h = 0.5 * (basket.wall_m + basket.wall_height_m);
      return {basket.center_W_m + Vec3(0.0, 0.0, half_h),
              std::hypot(out, out, half_h) + std::sqrt(2.0) * basket.offset_max_m};
    }
    case TaskKind::kGrasp:
    case TaskKind::kPlace:
    case TaskKind::kMoving:
      break;
  }
  return {keyPoint(), 0.0};
}

std::vector<OrientedBox> Scene::taskBoxes(const Condition& c) const {
  switch (task) {
    case TaskKind::kGate: {
      const GatePose g = gatePose(c);
      return {g.bars.begin(), g.bars.end()};
    }
    case TaskKind::kThrow: {
      const BasketPose b = basketPose(c);
      return {b.walls.begin(), b.walls.end()};
    }
    case TaskKind::kGrasp:
    case TaskKind::kPlace:  // the collection box's walls are the scene's tables
    case TaskKind::kMoving:
      break;
  }
  return {};
}

GatePose Scene::gatePose(const Condition& c) const {
  TALON_DEMAND(task == TaskKind::kGate && c.task.size() == 2,
               "Scene::gatePose: not a gate condition");
  return scene::gatePose(gate, c.task[0], c.task[1]);
}

std::string Scene::taskConditionProblem(const Condition& c, double clearance_m) const {
  const std::vector<std::string> names = taskConditionNames(task);
  if (c.task.size() != static_cast<Eigen::Index>(names.size()))
    return fmt::format("the {} task's condition has {} entries (start, end{}), not {}",
                       enumName(task), 6 + names.size(), names.empty() ? "" : " and its own",
                       c.size());
  if (!c.task.allFinite()) return "the condition's task entries are not finite";
  if (task == TaskKind::kGate) {
    constexpr double kSlackDeg = 1e-9;
    const struct {
      const char* name;
      double rad, min_deg, max_deg;
    } angles[] = {{"roll", c.task[0], gate.roll_min_deg, gate.roll_max_deg},
                  {"pitch", c.task[1], gate.pitch_min_deg, gate.pitch_max_deg}};
    for (const auto& a : angles) {
      const double deg = rad2deg(a.rad);
      if (deg < a.min_deg - kSlackDeg || deg > a.max_deg + kSlackDeg)
        return fmt::format(
            "the gate {} {:.4g} rad ({:.4g} deg) is outside the scene's [{}, {}] deg", a.name,
            a.rad, deg, a.min_deg, a.max_deg);
    }
  } else if (task == TaskKind::kMoving) {
    constexpr double kSlackM_S = 1e-9;
    const double speed = std::hypot(c.task[0], c.task[1]);
    if (speed > motion.speed_max_m_s + kSlackM_S)
      return fmt::format("the object's speed {:.4g} m/s is beyond the scene's {} m/s", speed,
                         motion.speed_max_m_s);
    const Vec3 end = localToWorld(c.end_local_m);
    for (const Primitive& t : tables)
      if (((end - t.center_W_m).head<2>().cwiseAbs().array() <= t.half_extents_m.head<2>().array())
              .all())
        return "the end is above a table (the robot carries the object off the table)";
  } else if (task == TaskKind::kThrow) {
    constexpr double kSlackM = 1e-9;
    for (int k = 0; k < 2; ++k)
      if (std::abs(c.task[k]) > basket.offset_max_m + kSlackM)
        return fmt::format("the basket's {} offset {:.4g} m is outside the scene's +-{} m",
                           k == 0 ? "x" : "y", c.task[k], basket.offset_max_m);
  }
  const std::vector<OrientedBox> boxes = taskBoxes(c);
  const std::pair<const char*, Vec3> ends[] = {{"start", c.start_local_m}, {"end", c.end_local_m}};
  for (const auto& [name, p] : ends)
    for (const OrientedBox& box : boxes)
      if (box.signedDistance(localToWorld(p)) < clearance_m)
        return fmt::format("the {} is within {:.3g} m of the {}", name, clearance_m,
                           task == TaskKind::kGate ? "gate's bars" : "basket");
  return "";
}

double Scene::clearance(const Vec3& p_W, Vec3* gradient) const {
  double best = std::numeric_limits<double>::infinity();
  Vec3 g;
  for (const auto* list : {&tables, &obstacles})
    for (const Primitive& prim : *list) {
      const double d = prim.signedDistance(p_W, gradient != nullptr ? &g : nullptr);
      if (d < best) {
        best = d;
        if (gradient != nullptr) *gradient = g;
      }
    }
  return best;
}

void Scene::validate() const {
  const FieldCheck root(source);
  root.finite("ground_z_m", ground_z_m);
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const FieldCheck t = root.nested(fmt::format("tables[{}]", i));
    t.finite("center_W_m", tables[i].center_W_m);
    for (int k = 0; k < 3; ++k)
      t.positive("size_m", tables[i].half_extents_m[k]);
  }
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const FieldCheck o = root.nested(fmt::format("obstacles[{}]", i));
    o.finite("center_W_m", obstacles[i].center_W_m);
    for (int k = 0; k < 3; ++k)
      o.positive("size", obstacles[i].half_extents_m[k]);
  }
  ConditionRanges::schema().check(root.nested("conditions"), conditions);
  if (task == TaskKind::kGate) {
    const FieldCheck g = root.nested("gate");
    GateSpec::schema().check(g, gate);
    g.less("roll_min_deg", gate.roll_min_deg, "roll_max_deg", gate.roll_max_deg);
    g.less("pitch_min_deg", gate.pitch_min_deg, "pitch_max_deg", gate.pitch_max_deg);
  }
  if (task == TaskKind::kThrow) {
    const FieldCheck b = root.nested("basket");
    BasketSpec::schema().check(b, basket);
    b.require(2.0 * basket.ball_radius_m < basket.inner_m, "ball_radius_m",
              "the ball must fit inside the basket");
    b.require(basket.center_W_m.z() >= ground_z_m - 1e-9, "center_W_m",
              "the basket is below the ground");
  }
  if (task == TaskKind::kPlace) PlaceSpec::schema().check(root.nested("place"), place);
  if (task == TaskKind::kMoving) {
    const FieldCheck m = root.nested("motion");
    MotionSpec::schema().check(m, motion);
    m.require((motion.cart_size_m.head<2>().array() < object.size_m.head<2>().array()).all(),
              "cart_size_m", "the cart must fit under the object (inside its footprint)");
    m.require(motion.estimate_window_s * motion.observation_rate_hz >= 2.0 - 1e-9,
              "estimate_window_s", "must hold at least two observations (window x rate >= 2)");
  }
  if (!hasObject()) return;
  ObjectSpec::schema().check(root.nested("object"), object);
  GraspSpec::schema().check(root.nested("grasp"), grasp);
  const FieldCheck g = root.nested("grasp");
  g.require(grasp.depth_m < object.size_m.z(), "depth_m", "must be less than the object height");
  g.require(grasp.held_offset_m.z() == 0.0, "held_offset_m", "is horizontal: its z must be 0");
  g.require(grasp.held_offset_m.head<2>().norm() <= 0.5 * object.size_m.head<2>().norm(),
            "held_offset_m", "must keep the grasp point over the object");
  g.require(std::abs(grasp.o_des_W.norm() - 1.0) < 1e-6, "o_des_W", "must be a unit vector");
  root.require(object.center_W_m.z() - 0.5 * object.size_m.z() >= ground_z_m - 1e-9, "object",
               "the object is below the ground");
  // The object rests on a support (the ground, or the top of a table under its centre) and no
  // table reaches into it: a floating object or one inside a table is a mistyped scene, and the
  // simulator would drop it or throw it out of the table before the flight starts.
  const Vec3 half = 0.5 * object.size_m;
  const double bottom = object.center_W_m.z() - half.z();
  // The moving task's cart rides a table top, never the ground.
  bool supported = task != TaskKind::kMoving && std::abs(bottom - ground_z_m) <= kRestToleranceM;
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const Primitive& t = tables[i];
    const Vec3 gap = (object.center_W_m - t.center_W_m).cwiseAbs() - half - t.half_extents_m;
    root.require(
        gap.maxCoeff() >= -kRestToleranceM, "object",
        fmt::format("the object is inside tables[{}] (by {:.1f} mm)", i, -1e3 * gap.maxCoeff()));
    const bool over = ((object.center_W_m - t.center_W_m).head<2>().cwiseAbs().array() <=
                       t.half_extents_m.head<2>().array())
                          .all();
    if (over && std::abs(bottom - supportAbove(t.topZ())) <= kRestToleranceM) supported = true;
  }
  root.require(supported, "object",
               fmt::format("the object does not rest on the ground or a table top{} (its bottom "
                           "face is at z = {:.3f} m; a table under its centre or the ground must "
                           "be there, within {:.0f} mm)",
                           task == TaskKind::kMoving ? " raised by the cart" : "", bottom,
                           1e3 * kRestToleranceM));
}

namespace {
Primitive readPrimitive(YamlReader& r) {
  Shape shape = Shape::kBox;
  r.readChoice("type", shape);
  Vec3 center = Vec3::Zero();
  r.read("center_W_m", center);
  std::string name;
  r.read("name", name);
  Primitive prim;
  if (shape == Shape::kBox) {
    Vec3 size = Vec3::Constant(0.1);
    r.read("size_m", size);
    prim = Primitive::box(center, size, name);
  } else if (shape == Shape::kCylinder) {
    double radius = 0.1, height = 1.0;
    r.read("radius_m", radius);
    r.read("height_m", height);
    prim = Primitive::cylinder(center, radius, height, name);
  } else {
    double radius = 0.1;
    r.read("radius_m", radius);
    prim = Primitive::sphere(center, radius, name);
  }
  r.finish();
  return prim;
}

void checkConditions(const FieldCheck& c, const ConditionRanges& r) {
  for (int k = 0; k < 3; ++k) {
    c.less("start_min_m", r.start_min_m[k], "start_max_m", r.start_max_m[k]);
    c.less("end_min_m", r.end_min_m[k], "end_max_m", r.end_max_m[k]);
  }
  c.less("start_distance_min_m", r.start_distance_min_m, "start_distance_max_m",
         r.start_distance_max_m);
  c.less("end_distance_min_m", r.end_distance_min_m, "end_distance_max_m", r.end_distance_max_m);
  c.less("height_min_m", r.height_min_m, "height_max_m", r.height_max_m);
}
}  // namespace

std::vector<Primitive> readPrimitives(YamlReader& reader, const std::string& key) {
  std::vector<Primitive> out;
  for (YamlReader& item : reader.list(key))
    out.push_back(readPrimitive(item));
  return out;
}

std::vector<Primitive> readTables(YamlReader& reader, const std::string& source) {
  std::vector<Primitive> tables = readPrimitives(reader, "tables");
  for (std::size_t i = 0; i < tables.size(); ++i)
    if (tables[i].shape != Shape::kBox)
      throw ConfigError(fmt::format("{}: tables[{}]: every table must be a box", source, i));
  return tables;
}

TALON_DEFINE_SCHEMA(ObjectSpec, TALON_OBJECT_FIELDS)
TALON_DEFINE_SCHEMA(GraspSpec, TALON_GRASP_FIELDS)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(ConditionRanges, TALON_CONDITION_FIELDS, checkConditions)

Scene loadScene(const std::string& path) {
  YamlReader reader = YamlReader::fromFile(path);
  Scene s;
  s.source = path;
  reader.read("name", s.name);
  reader.readChoice("task", s.task);
  reader.read("ground_z_m", s.ground_z_m);
  s.tables = readTables(reader, path);
  s.obstacles = readPrimitives(reader, "obstacles");
  if (s.hasObject()) {
    YamlReader o = reader.child("object");
    ObjectSpec::schema().read(o, s.object);
    YamlReader g = reader.child("grasp");
    GraspSpec::schema().read(g, s.grasp);
  }
  if (s.task == TaskKind::kGate) {
    YamlReader gate = reader.child("gate");
    GateSpec::schema().read(gate, s.gate);
  }
  if (s.task == TaskKind::kThrow) {
    YamlReader basket = reader.child("basket");
    BasketSpec::schema().read(basket, s.basket);
  }
  if (s.task == TaskKind::kPlace) {
    YamlReader place = reader.child("place");
    PlaceSpec::schema().read(place, s.place);
  }
  if (s.task == TaskKind::kMoving) {
    YamlReader motion = reader.child("motion");
    MotionSpec::schema().read(motion, s.motion);
  }
  YamlReader c = reader.child("conditions");
  ConditionRanges::schema().read(c, s.conditions);
  reader.finish();
  s.validate();
  return s;
}

std::string defaultScenePath() {
  return dataPath("config/scenes/grasp.yaml");
}

VecX Condition::vector() const {
  VecX c(size());
  c << start_local_m, end_local_m, task;
  return c;
}

Condition Condition::of(const Vec3& start, const Vec3& end, VecX task) {
  Condition out;
  out.start_local_m = start;
  out.end_local_m = end;
  out.task = std::move(task);
  return out;
}

Condition Condition::fromVector(const VecX& c) {
  TALON_DEMAND(c.size() >= 6, "Condition::fromVector: fewer than 6 entries");
  return of(c.head<3>(), c.segment<3>(3), c.tail(c.size() - 6));
}

Condition drawCondition(const ConditionRanges& r, Rng& rng) {
  Condition c;
  if (r.through()) {
    for (int k = 0; k < 3; ++k)
      c.start_local_m[k] = rng.uniform(r.start_min_m[k], r.start_max_m[k]);
    for (int k = 0; k < 3; ++k)
      c.end_local_m[k] = rng.uniform(r.end_min_m[k], r.end_max_m[k]);
    return c;
  }
  // Start behind the grasp point (azimuth measured from -x), end anywhere within +-end_azimuth
  // of straight ahead (+x).
  const double ds = rng.uniform(r.start_distance_min_m, r.start_distance_max_m);
  const double as = deg2rad(rng.uniform(-r.start_azimuth_deg, r.start_azimuth_deg));
  const double zs = rng.uniform(r.height_min_m, r.height_max_m);
  const double de = rng.uniform(r.end_distance_min_m, r.end_distance_max_m);
  const double ae = deg2rad(rng.uniform(-r.end_azimuth_deg, r.end_azimuth_deg));
  const double ze = rng.uniform(r.height_min_m, r.height_max_m);
  c.start_local_m = Vec3(-ds * std::cos(as), ds * std::sin(as), zs);
  c.end_local_m = Vec3(de * std::cos(ae), de * std::sin(ae), ze);
  return c;
}

std::vector<Vec3> carriedBottom(const Scene& scene) {
  const Vec3 centre = Vec3(scene.grasp.held_offset_m.x(), scene.grasp.held_offset_m.y(), 0.0) -
                      Vec3(0.0, 0.0, scene.object.size_m.z() - scene.grasp.depth_m);
  const double hx = 0.5 * scene.object.size_m.x(), hy = 0.5 * scene.object.size_m.y();
  return {centre, centre + Vec3(hx, hy, 0.0), centre + Vec3(hx, -hy, 0.0),
          centre + Vec3(-hx, hy, 0.0), centre + Vec3(-hx, -hy, 0.0)};
}

Scene translated(const Scene& scene, const Vec3& shift_m) {
  Scene s = scene;
  s.ground_z_m += shift_m.z();
  for (std::vector<Primitive>* list : {&s.tables, &s.obstacles})
    for (Primitive& p : *list)
      p.center_W_m += shift_m;
  s.object.center_W_m += shift_m;
  s.gate.center_W_m += shift_m;
  s.basket.center_W_m += shift_m;
  return s;
}

std::string conditionRangeProblem(const ConditionRanges& r, const Condition& c) {
  constexpr double kTol = 1e-9;
  const auto outside = [](double x, double lo, double hi) {
    return !(x >= lo - kTol && x <= hi + kTol);
  };
  if (r.through()) {
    for (int k = 0; k < 3; ++k) {
      if (outside(c.start_local_m[k], r.start_min_m[k], r.start_max_m[k]))
        return "its start is outside the start box";
      if (outside(c.end_local_m[k], r.end_min_m[k], r.end_max_m[k]))
        return "its end is outside the end box";
    }
    return "";
  }
  // As drawCondition: the start's azimuth from -x, the end's from +x.
  const Vec3& s = c.start_local_m;
  const Vec3& e = c.end_local_m;
  const auto side = [&](const char* name, const char* from, double distance, double azimuth,
                        double distance_min, double distance_max, double azimuth_max) {
    if (outside(distance, distance_min, distance_max))
      return fmt::format("its {} is {:.2f} m from the key point (range {}-{} m)", name, distance,
                         distance_min, distance_max);
    if (outside(std::abs(azimuth), 0.0, azimuth_max))
      return fmt::format("its {} is {:.0f} deg off {} (within {} deg)", name, azimuth, from,
                         azimuth_max);
    return std::string();
  };
  if (std::string why = side("start", "the approach direction", s.head<2>().norm(),
                             rad2deg(std::atan2(s.y(), -s.x())), r.start_distance_min_m,
                             r.start_distance_max_m, r.start_azimuth_deg);
      !why.empty())
    return why;
  if (std::string why =
          side("end", "straight ahead", e.head<2>().norm(), rad2deg(std::atan2(e.y(), e.x())),
               r.end_distance_min_m, r.end_distance_max_m, r.end_azimuth_deg);
      !why.empty())
    return why;
  for (const auto& [name, z] : {std::pair{"start", s.z()}, std::pair{"end", e.z()}})
    if (outside(z, r.height_min_m, r.height_max_m))
      return fmt::format("its {} is {:.2f} m above the key point (range {} to {} m)", name, z,
                         r.height_min_m, r.height_max_m);
  return "";
}

Condition drawCondition(const Scene& scene, Rng& rng) {
  Condition c = drawCondition(scene.conditions, rng);
  if (scene.task == TaskKind::kGate) {
    const GateSpec& g = scene.gate;
    c.task = VecX(2);
    c.task << deg2rad(rng.uniform(g.roll_min_deg, g.roll_max_deg)),
        deg2rad(rng.uniform(g.pitch_min_deg, g.pitch_max_deg));
  } else if (scene.task == TaskKind::kThrow) {
    const double m = scene.basket.offset_max_m;
    c.task = VecX(2);
    c.task << rng.uniform(-m, m), rng.uniform(-m, m);
  } else if (scene.task == TaskKind::kMoving) {
    const MotionSpec& m = scene.motion;
    const double speed = rng.uniform(0.0, m.speed_max_m_s);
    const double reverse = m.reversible && rng.uniform() < 0.5 ? 180.0 : 0.0;
    const double heading =
        deg2rad(m.heading_deg + reverse + rng.uniform(-m.heading_spread_deg, m.heading_spread_deg));
    c.task = VecX(2);
    c.task << speed * std::cos(heading), speed * std::sin(heading);
  }
  return c;
}

ConditionSampler::ConditionSampler(const Scene& scene, double clearance_m, const Vec3& ee_offset_m,
                                   double ee_clearance_m)
    : scene_(&scene),
      clearance_m_(clearance_m),
      ee_offset_m_(ee_offset_m),
      ee_clearance_m_(ee_clearance_m) {}

bool ConditionSampler::collides(const Vec3& p_local) const {
  const Vec3 p = scene_->localToWorld(p_local);
  const Vec3 ee = p + ee_offset_m_;
  if (p.z() - clearance_m_ < scene_->ground_z_m || ee.z() - ee_clearance_m_ < scene_->ground_z_m)
    return true;
  if (scene_->clearance(p) < clearance_m_ || scene_->clearance(ee) < ee_clearance_m_) return true;
  if (!scene_->hasObject()) return false;
  const Primitive object = scene_->objectPrimitive();
  return object.signedDistance(p, nullptr) < clearance_m_ ||
         object.signedDistance(ee, nullptr) < ee_clearance_m_;
}

Condition ConditionSampler::sample(std::uint64_t seed, std::uint64_t index, int* rejected) const {
  Rng rng = Rng::forStream(seed, index);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    const Condition c = drawCondition(*scene_, rng);
    if (!collides(c.start_local_m) && !collides(c.end_local_m) &&
        scene_->taskConditionProblem(c, clearance_m_).empty()) {
      if (rejected != nullptr) *rejected = attempt;
      return c;
    }
  }
  throw InputError(scene_->source +
                   ": conditions: 1000 draws in a row collide with the scene (is the range inside "
                   "an obstacle?)");
}

}  // namespace talon::scene
