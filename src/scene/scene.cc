#include "talon/scene/scene.h"

#include <fmt/format.h>

#include <limits>

#include "talon/core/config.h"
#include "talon/core/error.h"

namespace talon::scene {

Scene Scene::defaultScene() {
  Scene s;
  s.tables.push_back(Primitive::box(Vec3(0.0, 0.0, 0.375), Vec3(0.6, 0.6, 0.75), "table"));
  return s;
}

Vec3 Scene::graspPoint() const {
  return object.center_W_m + Vec3(0.0, 0.0, 0.5 * object.size_m.z() - grasp.depth_m);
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
  ObjectSpec::schema().check(root.nested("object"), object);
  GraspSpec::schema().check(root.nested("grasp"), grasp);
  const FieldCheck g = root.nested("grasp");
  g.require(grasp.depth_m < object.size_m.z(), "depth_m", "must be less than the object height");
  g.require(std::abs(grasp.o_des_W.norm() - 1.0) < 1e-6, "o_des_W", "must be a unit vector");
  ConditionRanges::schema().check(root.nested("conditions"), conditions);
  root.require(object.center_W_m.z() - 0.5 * object.size_m.z() >= ground_z_m - 1e-9, "object",
               "the object is below the ground");
}

namespace {
Primitive readPrimitive(YamlReader& r, const std::string& default_shape) {
  std::string type = default_shape;
  r.read("type", type);
  Vec3 center = Vec3::Zero();
  r.read("center_W_m", center);
  std::string name;
  r.read("name", name);
  Primitive prim;
  if (type == "box") {
    Vec3 size = Vec3::Constant(0.1);
    r.read("size_m", size);
    prim = Primitive::box(center, size, name);
  } else if (type == "cylinder") {
    double radius = 0.1, height = 1.0;
    r.read("radius_m", radius);
    r.read("height_m", height);
    prim = Primitive::cylinder(center, radius, height, name);
  } else if (type == "sphere") {
    double radius = 0.1;
    r.read("radius_m", radius);
    prim = Primitive::sphere(center, radius, name);
  } else {
    throw ConfigError(r.where("type") + ": must be box, cylinder or sphere (got '" + type + "')");
  }
  r.finish();
  return prim;
}

std::vector<Primitive> readList(YamlReader& reader, const std::string& key,
                                const std::string& default_shape) {
  std::vector<Primitive> out;
  for (YamlReader& item : reader.list(key))
    out.push_back(readPrimitive(item, default_shape));
  return out;
}

void checkConditions(const FieldCheck& c, const ConditionRanges& r) {
  for (int k = 0; k < 3; ++k) {
    c.less("start_min_m", r.start_min_m[k], "start_max_m", r.start_max_m[k]);
    c.less("end_min_m", r.end_min_m[k], "end_max_m", r.end_max_m[k]);
  }
}
}  // namespace

TALON_DEFINE_SCHEMA(ObjectSpec, TALON_OBJECT_FIELDS)
TALON_DEFINE_SCHEMA(GraspSpec, TALON_GRASP_FIELDS)
TALON_DEFINE_SCHEMA_WITH_RELATIONS(ConditionRanges, TALON_CONDITION_FIELDS, checkConditions)

Scene loadScene(const std::string& path) {
  YamlReader reader = YamlReader::fromFile(path);
  Scene s;
  s.source = path;
  reader.read("name", s.name);
  reader.read("ground_z_m", s.ground_z_m);
  s.tables = readList(reader, "tables", "box");
  for (const Primitive& t : s.tables)
    if (t.shape != Shape::kBox) throw ConfigError(path + ": tables: every table must be a box");
  s.obstacles = readList(reader, "obstacles", "box");
  YamlReader o = reader.child("object");
  ObjectSpec::schema().read(o, s.object);
  YamlReader g = reader.child("grasp");
  GraspSpec::schema().read(g, s.grasp);
  YamlReader c = reader.child("conditions");
  ConditionRanges::schema().read(c, s.conditions);
  reader.finish();
  s.validate();
  return s;
}

std::string defaultScenePath() {
  return std::string(TALON_SOURCE_DIR) + "/config/scenes/grasp.yaml";
}

Vec6 Condition::vector() const {
  Vec6 c;
  c << start_local_m, end_local_m;
  return c;
}

Condition Condition::fromVector(const Vec6& c) {
  return {c.head<3>(), c.tail<3>()};
}

Condition sampleCondition(const ConditionRanges& ranges, std::uint64_t seed, std::uint64_t index) {
  Rng rng = Rng::forStream(seed, index);
  Condition c;
  for (int k = 0; k < 3; ++k)
    c.start_local_m[k] = rng.uniform(ranges.start_min_m[k], ranges.start_max_m[k]);
  for (int k = 0; k < 3; ++k)
    c.end_local_m[k] = rng.uniform(ranges.end_min_m[k], ranges.end_max_m[k]);
  return c;
}

}  // namespace talon::scene
