#include "talon/experiments/consistency.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "talon/core/error.h"
#include "talon/core/parallel.h"
#include "talon/core/rng.h"
#include "talon/core/statistics.h"
#include "talon/planner/trajectory_file.h"

namespace talon::experiments {

std::vector<Vec3> equalArcSamples(const std::vector<Vec3>& path, int n) {
  TALON_DEMAND(n >= 2 && !path.empty(), "equalArcSamples: need a path and n >= 2");
  std::vector<double> s(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i)
    s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  std::vector<Vec3> out(n);
  const double total = s.back();
  std::size_t seg = 0;
  for (int k = 0; k < n; ++k) {
    const double target = total * k / (n - 1);
    while (seg + 2 < path.size() && s[seg + 1] < target)
      ++seg;
    if (path.size() == 1 || total <= 0.0) {
      out[k] = path.front();
      continue;
    }
    const double len = s[seg + 1] - s[seg];
    const double a = len > 0.0 ? std::clamp((target - s[seg]) / len, 0.0, 1.0) : 0.0;
    out[k] = (1.0 - a) * path[seg] + a * path[seg + 1];
  }
  return out;
}

double discreteFrechet(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  TALON_DEMAND(!a.empty() && !b.empty(), "discreteFrechet: empty path");
  const std::size_t n = a.size(), m = b.size();
  std::vector<double> prev(m), cur(m);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      const double d = (a[i] - b[j]).norm();
      if (i == 0 && j == 0)
        cur[j] = d;
      else if (i == 0)
        cur[j] = std::max(cur[j - 1], d);
      else if (j == 0)
        cur[j] = std::max(prev[j], d);
      else
        cur[j] = std::max(std::min({prev[j], prev[j - 1], cur[j - 1]}), d);
    }
    std::swap(prev, cur);
  }
  return prev[m - 1];
}

namespace {
using Json = nlohmann::ordered_json;

// The world end-effector path of (c, z), sampled at @p rate_hz.
std::vector<Vec3> endEffectorPath(const planner::Pipeline& pipeline, const scene::Condition& c,
                                  const VecX& z, double rate_hz = 200.0) {
  const opt::ProblemModel& model = pipeline.model();
  return model.endEffectorPositions(model.sampleTrajectory(c, z, rate_hz));
}

// The optimized z from a guess (nullopt-like: empty when the guess cannot be optimized).
VecX optimized(const planner::Pipeline& pipeline, const scene::Condition& c, const VecX& z0,
               opt::Workspace& ws) {
  planner::InitResult g;
  g.ok = true;
  g.z = z0;
  g.method = "perturbed";
  const planner::PlanResult r = pipeline.planFrom(c, g, ws, {false});
  if (r.optimization.status == opt::SolveStatus::kInvalidInput) return {};
  return r.optimization.z;
}

std::vector<Vec3> samplesOf(const planner::Pipeline& pipeline, const scene::Condition& c,
                            const VecX& z, int n) {
  return equalArcSamples(endEffectorPath(pipeline, c, z), n);
}

// ---- (a, b)
Json sensitivity(const planner::Pipeline& pipeline, const planner::Initializer& init,
                 const ConsistencyOptions& o, const std::function<void(int, int)>& tick) {
  const traj::ZLayout layout = pipeline.layout();
  const int w = layout.waypoints();
  const int np = static_cast<int>(o.position_deltas_m.size());
  const int nd = static_cast<int>(o.duration_deltas.size());
  const int per = w * 6 * np + nd;
  const int total = o.sensitivity_conditions * per;
  std::vector<double> dist(total, std::numeric_limits<double>::quiet_NaN());
  std::vector<VecX> base_z(o.sensitivity_conditions), init_z(o.sensitivity_conditions);
  std::vector<std::vector<Vec3>> base_path(o.sensitivity_conditions);
  std::vector<scene::Condition> cond(o.sensitivity_conditions);
  parallelFor(
      o.sensitivity_conditions, o.threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int i) {
        cond[i] = pipeline.sampleCondition(o.seed, i);
        const planner::InitResult g = init.initialize(cond[i]);
        if (!g.ok) return;
        init_z[i] = g.z;
        base_z[i] = optimized(pipeline, cond[i], g.z, ws);
        if (base_z[i].size() > 0) base_path[i] = samplesOf(pipeline, cond[i], base_z[i], o.samples);
      });
  std::atomic<int> done{0};
  parallelFor(
      total, o.threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int job) {
        const int i = job / per, k = job % per;
        if (base_path[i].empty()) return;
        VecX z0 = init_z[i];
        if (k < w * 6 * np) {
          const int wp = k / (6 * np), coord = (k / np) % 6, d = k % np;
          z0[6 * wp + coord] += o.position_deltas_m[d];
        } else {
          z0.tail(layout.pieces()) *= 1.0 + o.duration_deltas[k - w * 6 * np];
        }
        const VecX z = optimized(pipeline, cond[i], z0, ws);
        if (z.size() > 0)
          dist[job] = discreteFrechet(samplesOf(pipeline, cond[i], z, o.samples), base_path[i]);
        tick(++done, total);
      });
  // Mean over conditions of each (waypoint, coordinate, delta) and duration delta.
  auto mean = [&](int k) {
    double s = 0.0;
    int c = 0;
    for (int i = 0; i < o.sensitivity_conditions; ++i)
      if (std::isfinite(dist[i * per + k])) {
        s += dist[i * per + k];
        ++c;
      }
    return c > 0 ? s / c : std::numeric_limits<double>::quiet_NaN();
  };
  Json grid = Json::array();  // [waypoint][coordinate][delta]
  double max_pos = 0.0, max_dur = 0.0, sum_pos = 0.0, sum_dur = 0.0;
  int n_pos = 0, n_dur = 0;
  for (int wp = 0; wp < w; ++wp) {
    Json rows = Json::array();
    for (int coord = 0; coord < 6; ++coord) {
      Json v = Json::array();
      for (int d = 0; d < np; ++d) {
        const double m = mean(wp * 6 * np + coord * np + d);
        v.push_back(m);
        if (std::isfinite(m)) {
          max_pos = std::max(max_pos, m);
          sum_pos += m;
          ++n_pos;
        }
      }
      rows.push_back(v);
    }
    grid.push_back(rows);
  }
  Json dur = Json::array();
  for (int d = 0; d < nd; ++d) {
    const double m = mean(w * 6 * np + d);
    dur.push_back(m);
    if (std::isfinite(m)) {
      max_dur = std::max(max_dur, m);
      sum_dur += m;
      ++n_dur;
    }
  }
  return {{"waypoint_grid_m", grid},
          {"duration_m", dur},
          {"max_position_response_m", max_pos},
          {"max_duration_response_m", max_dur},
          {"mean_position_response_m", n_pos > 0 ? sum_pos / n_pos : 0.0},
          {"mean_duration_response_m", n_dur > 0 ? sum_dur / n_dur : 0.0}};
}

// ---- (c)
Json nearby(const planner::Pipeline& pipeline, const planner::Initializer& init,
            const ConsistencyOptions& o) {
  const scene::Condition base = pipeline.sampleCondition(o.seed + 7, 0);
  std::vector<scene::Condition> conds;
  Rng rng(o.seed + 11);
  for (int tries = 0;
       static_cast<int>(conds.size()) < o.nearby_samples && tries < 100 * o.nearby_samples;
       ++tries) {
    Vec6 v = base.vector();
    for (int k = 0; k < 6; ++k)
      v[k] += rng.uniform(-o.nearby_half_width_m, o.nearby_half_width_m);
    const scene::Condition c = scene::Condition::fromVector(v);
    if (pipeline.conditionProblem(c).empty()) conds.push_back(c);
  }
  const int n = static_cast<int>(conds.size());
  std::vector<std::vector<Vec3>> paths(n);
  parallelFor(
      n, o.threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int i) {
        const planner::InitResult g = init.initialize(conds[i]);
        if (!g.ok) return;
        const VecX z = optimized(pipeline, conds[i], g.z, ws);
        if (z.size() > 0) paths[i] = samplesOf(pipeline, conds[i], z, o.samples);
      });
  std::vector<int> ok;
  for (int i = 0; i < n; ++i)
    if (!paths[i].empty()) ok.push_back(i);
  if (ok.size() < 2) return {{"error", "fewer than two nearby conditions planned"}};
  int medoid = ok[0];
  double best = std::numeric_limits<double>::infinity();
  for (int i : ok) {
    double s = 0.0;
    for (int j : ok)
      if (j != i) s += discreteFrechet(paths[i], paths[j]);
    if (s < best) {
      best = s;
      medoid = i;
    }
  }
  const std::vector<Vec3>& m = paths[medoid];
  Json p10 = Json::array(), p90 = Json::array();
  std::vector<double> widths;
  for (int k = 0; k < o.samples; ++k) {
    const int a = std::max(0, k - 1), b = std::min(o.samples - 1, k + 1);
    Eigen::Vector2d t(m[b].x() - m[a].x(), m[b].z() - m[a].z());
    if (t.norm() < 1e-12) t = Eigen::Vector2d(1.0, 0.0);
    t.normalize();
    const Eigen::Vector2d nrm(-t.y(), t.x());
    std::vector<double> d;
    for (int i : ok)
      d.push_back(nrm.dot(Eigen::Vector2d(paths[i][k].x() - m[k].x(), paths[i][k].z() - m[k].z())));
    const double lo = percentile(d, 0.1), hi = percentile(d, 0.9);
    p10.push_back(lo);
    p90.push_back(hi);
    widths.push_back(hi - lo);
  }
  std::vector<double> to_medoid;
  for (int i : ok)
    if (i != medoid) to_medoid.push_back(discreteFrechet(paths[i], m));
  return {{"conditions", static_cast<int>(ok.size())},
          {"base_condition",
           {base.vector()[0], base.vector()[1], base.vector()[2], base.vector()[3],
            base.vector()[4], base.vector()[5]}},
          {"medoid_W", planner::pointsJson(m)},
          {"normal_p10_m", p10},
          {"normal_p90_m", p90},
          {"median_band_width_m", percentile(widths, 0.5)},
          {"median_frechet_to_medoid_m", percentile(to_medoid, 0.5)}};
}

// ---- (d-f)
struct Canonical {
  bool ok = false;
  std::vector<Vec3> world;  // 65 equal-arc samples, world
  VecX shape;               // pre and post parts, unit length, canonical frame
  double len_pre = 0.0, len_post = 0.0, t_pre = 0.0, t_post = 0.0;
  Mat3 R = Mat3::Identity();  // canonical -> world rotation
  Vec3 origin = Vec3::Zero();
};

constexpr int kPartSamples = 33;

Mat3 headingRotation(const opt::Endpoints& ends) {
  Vec3 d = ends.end_W - ends.start_W;
  d.z() = 0.0;
  const double yaw = d.norm() > 1e-9 ? std::atan2(d.y(), d.x()) : 0.0;
  return Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
}

Canonical canonical(const planner::Pipeline& pipeline, const scene::Condition& condition,
                    const VecX& z, int samples) {
  Canonical c;
  const opt::ProblemModel& model = pipeline.model();
  const traj::SampledTrajectory s = model.sampleTrajectory(condition, z, 200.0);
  const std::vector<Vec3> path = model.endEffectorPositions(s);
  std::vector<Vec3> pre, post;
  for (int k = 0; k < s.size(); ++k)
    (s.time(k) <= s.grasp_time_s ? pre : post).push_back(path[k]);
  if (pre.size() < 2 || post.empty()) return c;
  post.insert(post.begin(), pre.back());
  std::vector<Vec3> all = pre;
  all.insert(all.end(), post.begin() + 1, post.end());
  c.world = equalArcSamples(all, samples);
  c.R = headingRotation(model.endpoints(condition));
  c.origin = model.graspPoint();
  auto length = [](const std::vector<Vec3>& p) {
    double l = 0.0;
    for (std::size_t i = 1; i < p.size(); ++i)
      l += (p[i] - p[i - 1]).norm();
    return l;
  };
  c.len_pre = length(pre);
  c.len_post = length(post);
  if (c.len_pre < 1e-6 || c.len_post < 1e-6) return c;
  c.shape.resize(2 * kPartSamples * 3);
  const std::vector<Vec3> a = equalArcSamples(pre, kPartSamples),
                          b = equalArcSamples(post, kPartSamples);
  for (int k = 0; k < kPartSamples; ++k) {
    c.shape.segment<3>(3 * k) = c.R.transpose() * (a[k] - c.origin) / c.len_pre;
    c.shape.segment<3>(3 * (kPartSamples + k)) = c.R.transpose() * (b[k] - c.origin) / c.len_post;
  }
  c.t_pre = s.grasp_time_s;
  c.t_post = s.duration() - s.grasp_time_s;
  c.ok = true;
  return c;
}

std::vector<Vec3> reconstruct(const Canonical& frame, const VecX& mean_shape, const VecX& pc,
                              const Eigen::Matrix<double, 5, 1>& y, int samples) {
  const VecX shape = mean_shape + y[0] * pc;
  std::vector<Vec3> all;
  for (int k = 0; k < kPartSamples; ++k)
    all.push_back(frame.origin + frame.R * (y[1] * Vec3(shape.segment<3>(3 * k))));
  for (int k = 1; k < kPartSamples; ++k)
    all.push_back(frame.origin + frame.R * (y[2] * Vec3(shape.segment<3>(3 * (kPartSamples + k)))));
  return equalArcSamples(all, samples);
}

VecX quadraticFeatures(const Vec6& c) {
  VecX f(27);
  int i = 0;
  for (int a = 0; a < 6; ++a)
    f[i++] = c[a];
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b)
      f[i++] = c[a] * c[b];
  return f;
}

Json acrossConditions(const planner::Pipeline& pipeline, const planner::Initializer& init,
                      const ConsistencyOptions& o, const std::function<void(int, int)>& tick) {
  const int nd = o.development, ne = o.evaluation;
  std::vector<Canonical> dev(nd), eva(ne);
  std::vector<Vec6> cdev(nd), ceva(ne);
  std::atomic<int> done{0};
  parallelFor(
      nd + ne, o.threads, [&] { return pipeline.makeWorkspace(); },
      [&](opt::Workspace& ws, int k) {
        const bool is_dev = k < nd;
        const scene::Condition c = is_dev ? pipeline.sampleCondition(o.seed, 1000 + k)
                                          : pipeline.sampleCondition(o.seed + 1, k - nd);
        (is_dev ? cdev[k] : ceva[k - nd]) = c.vector();
        const planner::InitResult g = init.initialize(c);
        if (g.ok) {
          const VecX z = optimized(pipeline, c, g.z, ws);
          if (z.size() > 0) (is_dev ? dev[k] : eva[k - nd]) = canonical(pipeline, c, z, o.samples);
        }
        tick(++done, nd + ne);
      });
  std::vector<int> di;
  for (int k = 0; k < nd; ++k)
    if (dev[k].ok) di.push_back(k);
  if (di.size() < 30) return {{"error", "fewer than 30 development trajectories"}};
  const int n = static_cast<int>(di.size()), dim = static_cast<int>(dev[di[0]].shape.size());
  MatX S(n, dim);
  for (int r = 0; r < n; ++r)
    S.row(r) = dev[di[r]].shape.transpose();
  const VecX mean_shape = S.colwise().mean().transpose();
  const MatX centered = S.rowwise() - mean_shape.transpose();
  Eigen::SelfAdjointEigenSolver<MatX> eig(centered.transpose() * centered / n);
  const VecX pc = eig.eigenvectors().col(dim - 1);
  const double explained = eig.eigenvalues()[dim - 1] / std::max(1e-300, eig.eigenvalues().sum());
  MatX Y(n, 5);
  for (int r = 0; r < n; ++r) {
    const Canonical& c = dev[di[r]];
    Y(r, 0) = (c.shape - mean_shape).dot(pc);
    Y(r, 1) = c.len_pre;
    Y(r, 2) = c.len_post;
    Y(r, 3) = c.t_pre;
    Y(r, 4) = c.t_post;
  }
  const Eigen::Matrix<double, 5, 1> y_mean = Y.colwise().mean().transpose();
  // Quadratic model: ridge on standardized features with an unpenalized intercept.
  MatX F(n, 27);
  for (int r = 0; r < n; ++r)
    F.row(r) = quadraticFeatures(cdev[di[r]]).transpose();
  const VecX f_mean = F.colwise().mean().transpose();
  VecX f_std =
      ((F.rowwise() - f_mean.transpose()).array().square().colwise().mean()).sqrt().transpose();
  f_std = f_std.cwiseMax(1e-9);
  const MatX Fs = (F.rowwise() - f_mean.transpose()).array().rowwise() / f_std.transpose().array();
  const MatX A = Fs.transpose() * Fs + o.ridge * n * MatX::Identity(27, 27);
  const MatX W = A.ldlt().solve(Fs.transpose() * (Y.rowwise() - y_mean.transpose()));
  auto predictQuadratic = [&](const Vec6& c) -> Eigen::Matrix<double, 5, 1> {
    const VecX f = (quadraticFeatures(c) - f_mean).cwiseQuotient(f_std);
    return y_mean + W.transpose() * f;
  };
  std::vector<double> err_const, err_quad, reduction, time_const, time_quad;
  for (int k = 0; k < ne; ++k) {
    if (!eva[k].ok) continue;
    const Canonical& c = eva[k];
    const Eigen::Matrix<double, 5, 1> yq = predictQuadratic(ceva[k]);
    const double ec = discreteFrechet(reconstruct(c, mean_shape, pc, y_mean, o.samples), c.world);
    const double eq = discreteFrechet(reconstruct(c, mean_shape, pc, yq, o.samples), c.world);
    err_const.push_back(ec);
    err_quad.push_back(eq);
    reduction.push_back(ec - eq);
    time_const.push_back(std::max(std::abs(y_mean[3] - c.t_pre), std::abs(y_mean[4] - c.t_post)));
    time_quad.push_back(std::max(std::abs(yq[3] - c.t_pre), std::abs(yq[4] - c.t_post)));
  }
  Json examples = Json::array();  // (d): five development examples with their reconstruction
  for (int e = 0; e < 5 && e < n; ++e) {
    const int k = di[e * (n / 5)];
    examples.push_back(
        {{"optimized_W", planner::pointsJson(dev[k].world)},
         {"quadratic_W", planner::pointsJson(reconstruct(dev[k], mean_shape, pc,
                                                         predictQuadratic(cdev[k]), o.samples))}});
  }
  auto med = [](const std::vector<double>& v) { return v.empty() ? 0.0 : percentile(v, 0.5); };
  return {{"development", n},
          {"evaluation", static_cast<int>(err_const.size())},
          {"pc1_explained", explained},
          {"frechet_constant_m", err_const},
          {"frechet_quadratic_m", err_quad},
          {"timing_constant_s", time_const},
          {"timing_quadratic_s", time_quad},
          {"median_frechet_constant_m", med(err_const)},
          {"median_frechet_quadratic_m", med(err_quad)},
          {"median_paired_reduction_m", med(reduction)},
          {"median_timing_constant_s", med(time_const)},
          {"median_timing_quadratic_s", med(time_quad)},
          {"examples", examples}};
}
}  // namespace

nlohmann::ordered_json runConsistency(
    const planner::Pipeline& pipeline,
    const std::vector<std::pair<std::string, const planner::Initializer*>>& methods,
    const ConsistencyOptions& o,
    const std::function<void(const std::string&, int, int)>& progress) {
  if (o.samples < 2 || o.sensitivity_conditions < 1 || o.nearby_samples < 2 || o.development < 30 ||
      o.evaluation < 1)
    throw InputError(
        "consistency: need >= 2 samples, >= 1 sensitivity condition, >= 2 nearby "
        "conditions, >= 30 development and >= 1 evaluation conditions");
  Json out = Json::object();
  out["samples"] = o.samples;
  out["seed"] = o.seed;
  out["position_deltas_m"] = o.position_deltas_m;
  out["duration_deltas"] = o.duration_deltas;
  Json per = Json::object();
  std::mutex m;
  for (const auto& [name, init] : methods) {
    auto tick = [&, name = name](const std::string& stage) {
      return [&, stage, name](int d, int t) {
        std::lock_guard<std::mutex> lock(m);
        if (progress) progress(name + ": " + stage, d, t);
      };
    };
    Json r;
    r["sensitivity"] = sensitivity(pipeline, *init, o, tick("perturbations"));
    r["nearby"] = nearby(pipeline, *init, o);
    r["across"] = acrossConditions(pipeline, *init, o, tick("conditions"));
    per[name] = r;
  }
  out["methods"] = per;
  out["paper"] = {
      {"median_paired_reduction_m", {{"heuristic", 0.0046}, {"offline", 0.237}, {"online", 0.358}}},
      {"quadratic_online_below_offline_m", 0.064},
      {"quadratic_online_below_heuristic_m", 0.471}};
  return out;
}

std::string consistencyMarkdown(const nlohmann::ordered_json& j) {
  std::string md = fmt::format(
      "Trajectory consistency (world end-effector paths, discrete Frechet over {} equal-arc "
      "samples, seed {}):\n\n"
      "| method | (a) mean / (b) max response, waypoints [mm] | (a) mean / (b) max response, "
      "durations [mm] | (c) median 10-90 % band [mm] | (c) median Frechet to medoid [mm] | (e) "
      "constant / "
      "quadratic median error [m] | (e) median paired reduction [m] (paper) | (f) timing error "
      "constant / quadratic [s] |\n|---|---|---|---|---|---|---|---|\n",
      j["samples"].get<int>(), j["seed"].get<std::uint64_t>());
  for (const auto& [name, r] : j["methods"].items()) {
    const auto& s = r["sensitivity"];
    const auto& nb = r["nearby"];
    const auto& a = r["across"];
    const double paper = j["paper"]["median_paired_reduction_m"].contains(name)
                             ? j["paper"]["median_paired_reduction_m"][name].get<double>()
                             : std::numeric_limits<double>::quiet_NaN();
    auto num = [](const nlohmann::ordered_json& x, const char* k, double scale) {
      return x.contains(k) ? fmt::format("{:.1f}", scale * x[k].get<double>()) : std::string("-");
    };
    auto num3 = [](const nlohmann::ordered_json& x, const char* k) {
      return x.contains(k) ? fmt::format("{:.3f}", x[k].get<double>()) : std::string("-");
    };
    md += fmt::format(
        "| {} | {} / {} | {} / {} | {} | {} | {} / {} | {} ({:.3f}) | {} / {} |\n", name,
        num(s, "mean_position_response_m", 1e3), num(s, "max_position_response_m", 1e3),
        num(s, "mean_duration_response_m", 1e3), num(s, "max_duration_response_m", 1e3),
        num(nb, "median_band_width_m", 1e3), num(nb, "median_frechet_to_medoid_m", 1e3),
        num3(a, "median_frechet_constant_m"), num3(a, "median_frechet_quadratic_m"),
        num3(a, "median_paired_reduction_m"), paper, num3(a, "median_timing_constant_s"),
        num3(a, "median_timing_quadratic_s"));
  }
  return md;
}

}  // namespace talon::experiments
