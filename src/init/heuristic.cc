#include "talon/init/heuristic.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <queue>
#include <unordered_map>

#include "talon/core/config.h"
#include "talon/core/error.h"
#include "talon/core/paths.h"

namespace talon::init {

TALON_DEFINE_SCHEMA(HeuristicSettings, TALON_HEURISTIC_FIELDS)

void HeuristicSettings::validate(const std::string& source) const {
  schema().validate(*this, source);
}

HeuristicSettings loadHeuristicSettings(const std::string& path) {
  return HeuristicSettings::schema().load(path);
}

std::string defaultHeuristicPath() {
  return dataPath("config/heuristic.yaml");
}

HeuristicInitializer::HeuristicInitializer(const robot::RobotParams& robot,
                                           const scene::Scene& scene,
                                           const HeuristicSettings& settings,
                                           const traj::ZLayout& layout)
    : robot_(robot),
      scene_(scene),
      settings_(settings),
      layout_(layout),
      inflation_m_(robot.platform.collision_radius_m + robot.limits.collision_margin_m) {
  settings_.validate();
  TALON_DEMAND(layout.graspWaypoint() < layout.pieces(), "grasp waypoint out of range");
}

Vec3 HeuristicInitializer::graspPlatformPosition() const {
  return scene_.graspPoint() - robot_.platform.p_B_D_m -
         Vec3(0.0, 0.0, robot_.delta.grasp_extension_m);
}

bool HeuristicInitializer::platformBlocked(const Vec3& p_W) const {
  if (p_W.z() < scene_.ground_z_m + inflation_m_) return true;
  return scene_.clearance(p_W) < inflation_m_;
}

bool HeuristicInitializer::segmentFree(const Vec3& a, const Vec3& b) const {
  const double step = 0.5 * settings_.grid_resolution_m;
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
  for (int i = 0; i <= n; ++i)
    if (platformBlocked(a + (b - a) * (static_cast<double>(i) / n))) return false;
  return true;
}

bool HeuristicInitializer::search(const Vec3& from, const Vec3& to, const Vec3& lower,
                                  std::vector<Vec3>* path, std::string* message) const {
  const double res = settings_.grid_resolution_m;
  const Vec3 upper = from.cwiseMax(to).cwiseMax(lower) + Vec3::Constant(settings_.bounds_margin_m);
  const Vec3 lo = from.cwiseMin(to).cwiseMin(lower) - Vec3::Constant(settings_.bounds_margin_m);
  const Eigen::Vector3i dims = ((upper - lo) / res).array().ceil().cast<int>() + 1;
  auto cellOf = [&](const Vec3& p) -> Eigen::Vector3i {
    return ((p - lo) / res).array().round().cast<int>();
  };
  auto centre = [&](const Eigen::Vector3i& c) -> Vec3 { return lo + c.cast<double>() * res; };
  auto key = [&](const Eigen::Vector3i& c) {
    return (c.z() * dims.y() + c.y()) * dims.x() + c.x();
  };
  const Eigen::Vector3i start = cellOf(from), goal = cellOf(to);

  struct Node {
    double f;
    int key;
    bool operator<(const Node& o) const { return f > o.f; }
  };
  std::priority_queue<Node> open;
  std::unordered_map<int, double> g_cost;
  std::unordered_map<int, int> parent;
  std::unordered_map<int, char> blocked;
  auto isBlocked = [&](const Eigen::Vector3i& c) {
    const int k = key(c);
    auto it = blocked.find(k);
    if (it != blocked.end()) return it->second != 0;
    const bool b = platformBlocked(centre(c));
    blocked.emplace(k, b ? 1 : 0);
    return b;
  };
  auto cellFromKey = [&](int k) {
    return Eigen::Vector3i(k % dims.x(), (k / dims.x()) % dims.y(), k / (dims.x() * dims.y()));
  };
  g_cost[key(start)] = 0.0;
  open.push({(goal - start).cast<double>().norm(), key(start)});
  int expansions = 0;
  bool found = false;
  while (!open.empty()) {
    const Node node = open.top();
    open.pop();
    if (node.key == key(goal)) {
      found = true;
      break;
    }
    if (++expansions > settings_.max_expansions) break;
    const Eigen::Vector3i c = cellFromKey(node.key);
    const double gc = g_cost[node.key];
    if (node.f - (goal - c).cast<double>().norm() > gc + 1e-9) continue;  // stale entry
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Eigen::Vector3i nb = c + Eigen::Vector3i(dx, dy, dz);
          if ((nb.array() < 0).any() || (nb.array() >= dims.array()).any()) continue;
          if (nb != goal && isBlocked(nb)) continue;
          // The move itself must be free: a diagonal between two free cells can clip a corner.
          if (nb != goal && !segmentFree(centre(c), centre(nb))) continue;
          const double ng = gc + std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
          const int nk = key(nb);
          auto it = g_cost.find(nk);
          if (it != g_cost.end() && it->second <= ng) continue;
          g_cost[nk] = ng;
          parent[nk] = node.key;
          open.push({ng + (goal - nb).cast<double>().norm(), nk});
        }
  }
  if (!found) {
    *message = expansions > settings_.max_expansions
                   ? "path search exceeded its expansion budget"
                   : "no collision-free platform path in the search box";
    return false;
  }
  std::vector<Vec3> cells;
  for (int k = key(goal); k != key(start); k = parent[k])
    cells.push_back(centre(cellFromKey(k)));
  std::reverse(cells.begin(), cells.end());
  // Line-of-sight shortcutting from the exact endpoints.
  std::vector<Vec3> raw;
  raw.push_back(from);
  raw.insert(raw.end(), cells.begin(), cells.end());
  raw.back() = to;
  path->clear();
  path->push_back(from);
  std::size_t i = 0;
  while (i + 1 < raw.size()) {
    std::size_t j = raw.size() - 1;
    while (j > i + 1 && !segmentFree(raw[i], raw[j]))
      --j;
    path->push_back(raw[j]);
    i = j;
  }
  return true;
}

CorridorBox HeuristicInitializer::growBox(const Vec3& a, const Vec3& b) const {
  CorridorBox box{a.cwiseMin(b), a.cwiseMax(b)};
  // Grow each face in steps while the inflated platform stays free along the face centre.
  const double step = settings_.grid_resolution_m;
  for (int round = 0; round < 4; ++round)
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        CorridorBox trial = box;
        if (side == 0)
          trial.lower_m[axis] -= step;
        else
          trial.upper_m[axis] += step;
        Vec3 probe = 0.5 * (trial.lower_m + trial.upper_m);
        probe[axis] = side == 0 ? trial.lower_m[axis] : trial.upper_m[axis];
        if (!platformBlocked(probe)) box = trial;
      }
  return box;
}

HeuristicResult HeuristicInitializer::initialize(const Vec3& start_W, const Vec3& end_W) const {
  return initialize(start_W, end_W, VecX());
}

HeuristicResult HeuristicInitializer::initialize(const Vec3& start_W, const Vec3& end_W,
                                                 const VecX& task_entries) const {
  if (scene_.task != scene::TaskKind::kMoving)
    return build(start_W, end_W, task_entries, Vec3::Zero());
  // A moving object: plan to where it will be at the allocated grasp time, a fixed point found
  // by a few substitutions (the time allocation changes little with the shift).
  const auto t0 = std::chrono::steady_clock::now();
  const scene::Condition c =
      scene::Condition::of(scene_.worldToLocal(start_W), scene_.worldToLocal(end_W), task_entries);
  if (const std::string why = scene_.taskConditionProblem(c, 0.0); !why.empty()) {
    HeuristicResult r;
    r.message = why;
    return r;
  }
  HeuristicResult r = build(start_W, end_W, task_entries, Vec3::Zero());
  for (int k = 0; k < kMovingSubstitutions && r.ok; ++k)
    r = build(start_W, end_W, task_entries,
              scene_.graspPointAt(c, layout_.graspTime(r.z)) - scene_.graspPoint());
  r.init_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

HeuristicResult HeuristicInitializer::build(const Vec3& start_W, const Vec3& end_W,
                                            const VecX& task_entries,
                                            const Vec3& grasp_shift) const {
  const auto t0 = std::chrono::steady_clock::now();
  HeuristicResult result;
  auto fail = [&](const std::string& why) {
    result.ok = false;
    result.message = why;
    result.init_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return result;
  };
  if (!start_W.allFinite() || !end_W.allFinite()) return fail("start or end is not finite");
  if (platformBlocked(start_W))
    return fail("the start is inside an obstacle (inflated by the platform radius)");
  if (platformBlocked(end_W))
    return fail("the end is inside an obstacle (inflated by the platform radius)");
  const Vec3 home = robot_.delta.home_D_m;
  // The key waypoint's platform position and arm, and where the searched paths end before it
  // and start after it.
  Vec3 key_b, key_D, entry, exit;
  if (scene_.task == scene::TaskKind::kGate) {
    scene::Condition c = scene::Condition::of(scene_.worldToLocal(start_W),
                                              scene_.worldToLocal(end_W), task_entries);
    if (const std::string why = scene_.taskConditionProblem(c, 0.0); !why.empty()) return fail(why);
    const scene::GatePose pose = scene_.gatePose(c);
    key_b = pose.crossingPoint(robot::foldedProfileMidZ(robot_));
    key_D = home;
    entry = key_b - settings_.gate_approach_m * pose.normal();
    exit = key_b + settings_.gate_approach_m * pose.normal();
  } else if (scene_.task == scene::TaskKind::kThrow) {
    // Release above and before the basket, flying from the start towards it with the arm at
    // home; the optimizer then shapes the release so that the ball lands in it.
    scene::Condition c = scene::Condition::of(scene_.worldToLocal(start_W),
                                              scene_.worldToLocal(end_W), task_entries);
    if (const std::string why = scene_.taskConditionProblem(c, 0.0); !why.empty()) return fail(why);
    const Vec3 aim = scene_.basketPose(c).aim(scene_.basket.ball_radius_m);
    Vec3 u = aim - start_W;
    u.z() = 0.0;
    u = u.norm() > 1e-6 ? Vec3(u.normalized()) : Vec3::UnitX();
    const Vec3 release = aim - settings_.throw_distance_m * u + settings_.throw_height_m * e3();
    key_D = home;
    key_b = release - (robot_.platform.p_B_D_m + home);  // level, the ball at the grasp point
    entry = key_b - settings_.throw_approach_m * u;
    exit = key_b + settings_.throw_approach_m * u;
  } else {
    // The grasp, and the place (the same passage: down to the release point and up again);
    // a moving object's where it will be.
    if (task_entries.size() != (scene_.task == scene::TaskKind::kMoving ? 2 : 0))
      return fail(fmt::format("the {} task's condition has {} task entries", enumName(scene_.task),
                              task_entries.size()));
    key_b = entry = exit = graspPlatformPosition() + grasp_shift;
    key_D = Vec3(0.0, 0.0, robot_.delta.grasp_extension_m);
  }
  if (platformBlocked(entry) || platformBlocked(exit))
    return fail(scene_.hasObject()
                    ? "the grasp point is unreachable: the platform would collide above it"
                    : "the key passage is blocked (too low or inside an obstacle)");

  std::vector<Vec3> before, after;
  std::string why;
  const Vec3 lower_hint = key_b;
  if (!search(start_W, entry, lower_hint, &before, &why)) return fail(why + " (start -> key)");
  if (!search(exit, end_W, lower_hint, &after, &why)) return fail(why + " (key -> end)");
  if (entry != key_b) before.push_back(key_b);
  if (exit != key_b) after.insert(after.begin(), key_b);
  result.path_W = before;
  result.path_W.insert(result.path_W.end(), after.begin() + 1, after.end());
  for (std::size_t i = 0; i + 1 < result.path_W.size(); ++i)
    result.corridor.push_back(growBox(result.path_W[i], result.path_W[i + 1]));

  // Arc-length parametrisation of a polyline.
  auto length = [](const std::vector<Vec3>& p) {
    double l = 0.0;
    for (std::size_t i = 0; i + 1 < p.size(); ++i)
      l += (p[i + 1] - p[i]).norm();
    return l;
  };
  auto pointAt = [](const std::vector<Vec3>& p, double s) {
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      const double seg = (p[i + 1] - p[i]).norm();
      if (s <= seg || i + 2 == p.size())
        return Vec3(p[i] + (p[i + 1] - p[i]) * std::clamp(s / std::max(seg, 1e-12), 0.0, 1.0));
      s -= seg;
    }
    return p.back();
  };
  const double l_before = length(before), l_after = length(after);
  const int m = layout_.pieces();
  const int g = layout_.graspWaypoint();
  const Vec3 extended = key_D;
  result.z.resize(layout_.size());
  std::vector<double> arc(m + 1);  // arc length of the platform at each knot
  arc[0] = 0.0;
  for (int k = 1; k < m; ++k) {
    Vec3 p_b, p_D;
    if (k < g) {
      const double f = static_cast<double>(k) / g;
      p_b = pointAt(before, f * l_before);
      p_D = home + f * (extended - home);
      arc[k] = f * l_before;
    } else if (k == g) {
      p_b = key_b;
      p_D = extended;
      arc[k] = l_before;
    } else {
      const double f = static_cast<double>(k - g) / (m - g);
      p_b = pointAt(after, f * l_after);
      p_D = extended + f * (home - extended);
      arc[k] = l_before + f * l_after;
    }
    layout_.platform(result.z, k - 1) = p_b;
    layout_.endEffector(result.z, k - 1) = p_D;
  }
  arc[m] = l_before + l_after;

  // Trapezoidal speed profile over the whole path, rest to rest: time at arc length s.
  const double v = settings_.speed_m_s, a = settings_.acceleration_m_s2, total = arc[m];
  const double s_acc = std::min(0.5 * v * v / a, 0.5 * total);
  const double v_peak = std::sqrt(2.0 * a * s_acc);
  const double t_acc = v_peak / a;
  const double t_cruise = (total - 2.0 * s_acc) / std::max(v_peak, 1e-9);
  auto timeAt = [&](double s) {
    if (s <= s_acc) return std::sqrt(2.0 * s / a);
    if (s <= total - s_acc) return t_acc + (s - s_acc) / v_peak;
    const double rem = std::max(total - s, 0.0);
    return 2.0 * t_acc + t_cruise - std::sqrt(2.0 * rem / a);
  };
  for (int k = 0; k < m; ++k)
    layout_.duration(result.z, k) = std::max(timeAt(arc[k + 1]) - timeAt(arc[k]), 0.05);
  result.ok = true;
  result.init_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace talon::init
