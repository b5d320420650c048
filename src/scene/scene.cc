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
  const FieldCheck o = root.nested("object");
  o.finite("center_W_m", object.center_W_m);
  for (int k = 0; k < 3; ++k)
    o.positive("size_m", object.size_m[k]);
  o.positive("mass_kg", object.mass_kg);
  o.positive("friction", object.friction);
  const FieldCheck g = root.nested("grasp");
  g.nonNegative("depth_m", grasp.depth_m);
  g.require(grasp.depth_m < object.size_m.z(), "depth_m", "must be less than the object height");
  g.finite("v_des_W_m_s", grasp.v_des_W_m_s);
  g.finite("o_des_W", grasp.o_des_W);
  g.require(std::abs(grasp.o_des_W.norm() - 1.0) < 1e-6, "o_des_W", "must be a unit vector");
  const FieldCheck c = root.nested("conditions");
  for (int k = 0; k < 3; ++k) {
    c.less("start_min_m", conditions.start_min_m[k], "start_max_m", conditions.start_max_m[k]);
    c.less("end_min_m", conditions.end_min_m[k], "end_max_m", conditions.end_max_m[k]);
  }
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

std::vector<Primitive> readList(const YAML::Node& node, const std::string& source,
                                const std::string& key, const std::string& default_shape) {
  std::vector<Primitive> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsSequence()) throw ConfigError(fmt::format("{}: {}: expected a list", source, key));
  for (std::size_t i = 0; i < node.size(); ++i) {
    YAML::Emitter e;
    e << node[i];
    YamlReader r = YamlReader::fromString(e.c_str(), fmt::format("{}: {}[{}]", source, key, i));
    out.push_back(readPrimitive(r, default_shape));
  }
  return out;
}
}  // namespace

Scene loadScene(const std::string& path) {
  YamlReader reader = YamlReader::fromFile(path);
  Scene s;
  s.source = path;
  reader.read("name", s.name);
  reader.read("ground_z_m", s.ground_z_m);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: malformed YAML: {}", path, e.what()));
  }
  reader.markUsed("tables");
  reader.markUsed("obstacles");
  s.tables = readList(root["tables"], path, "tables", "box");
  for (const Primitive& t : s.tables)
    if (t.shape != Shape::kBox) throw ConfigError(path + ": tables: every table must be a box");
  s.obstacles = readList(root["obstacles"], path, "obstacles", "box");

  YamlReader o = reader.child("object");
  o.read("center_W_m", s.object.center_W_m);
  o.read("size_m", s.object.size_m);
  o.read("mass_kg", s.object.mass_kg);
  o.read("friction", s.object.friction);
  o.finish();
  YamlReader g = reader.child("grasp");
  g.read("depth_m", s.grasp.depth_m);
  g.read("v_des_W_m_s", s.grasp.v_des_W_m_s);
  g.read("o_des_W", s.grasp.o_des_W);
  g.finish();
  YamlReader c = reader.child("conditions");
  c.read("start_min_m", s.conditions.start_min_m);
  c.read("start_max_m", s.conditions.start_max_m);
  c.read("end_min_m", s.conditions.end_min_m);
  c.read("end_max_m", s.conditions.end_max_m);
  c.finish();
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
