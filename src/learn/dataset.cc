#include "talon/learn/dataset.h"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/learn/hdf5_file.h"

namespace talon::learn {

namespace {
constexpr const char* kSealTag = "talon-dataset";  // the file kind in the HDF5 seal
}  // namespace

TrajectoryDataset TrajectoryDataset::empty(int z_size, int condition_size) {
  TALON_DEMAND(condition_size >= 6, "TrajectoryDataset::empty: a condition has >= 6 entries");
  TrajectoryDataset d;
  d.c.resize(0, condition_size);
  d.z0.resize(0, z_size);
  d.u_star.resize(0, z_size);
  d.objective.resize(0);
  d.iterations.resize(0);
  return d;
}

void TrajectoryDataset::append(const VecX& condition, const VecX& initialization,
                               const VecX& optimized, double j, int iteration_count) {
  const int row = size();
  c.conservativeResize(row + 1, Eigen::NoChange);
  z0.conservativeResize(row + 1, Eigen::NoChange);
  u_star.conservativeResize(row + 1, Eigen::NoChange);
  objective.conservativeResize(row + 1);
  iterations.conservativeResize(row + 1);
  c.row(row) = condition.transpose();
  z0.row(row) = initialization.transpose();
  u_star.row(row) = optimized.transpose();
  objective[row] = j;
  iterations[row] = iteration_count;
}

void TrajectoryDataset::dropOldest(int n) {
  if (n <= 0) return;
  auto tail = [&](MatX& m) { m = m.bottomRows(m.rows() - n).eval(); };
  tail(c);
  tail(z0);
  tail(u_star);
  objective = objective.tail(objective.size() - n).eval();
  iterations = iterations.tail(iterations.size() - n).eval();
}

void TrajectoryDataset::save(const std::string& path) const {
  TALON_DEMAND(z0.rows() == c.rows() && u_star.rows() == c.rows() && objective.size() == c.rows() &&
                   iterations.size() == c.rows(),
               "dataset columns differ in length");
  const MatX objective_m = objective, iterations_m = iterations.cast<double>();
  std::map<std::string, std::string> attrs;
  for (const auto& [k, v] : attributes)
    if (k != "data_hash" && k != "checksum") attrs[k] = v;
  attrs["data_hash"] = hash();
  attrs["checksum"] = checksum();
  hdf5::write(path, kSealTag,
              {{"c", &c},
               {"z0", &z0},
               {"u_star", &u_star},
               {"J", &objective_m},
               {"iterations", &iterations_m}},
              attrs);
}

TrajectoryDataset TrajectoryDataset::load(const std::string& path) {
  const hdf5::Reader file(path, kSealTag, "regenerate it with talon dataset offline");
  TrajectoryDataset d;
  d.c = file.matrix("c", 0);  // 6 + the task's entries
  if (d.c.cols() < 6)
    throw InputError(
        fmt::format("{}: 'c' has {} columns, a condition at least 6", path, d.c.cols()));
  d.z0 = file.matrix("z0", 0);  // |z| columns (any layout)
  d.u_star = file.matrix("u_star", static_cast<int>(d.z0.cols()));
  d.objective = file.matrix("J", 1);
  const MatX iterations = file.matrix("iterations", 1);
  for (Eigen::Index r = 0; r < iterations.rows(); ++r)
    if (!(iterations(r, 0) >= 0.0 && iterations(r, 0) <= 1e9) ||
        iterations(r, 0) != std::floor(iterations(r, 0)))
      throw InputError(
          fmt::format("{}: row {} of 'iterations' is {}, not a count", path, r, iterations(r, 0)));
  d.iterations = iterations.col(0).cast<int>();
  d.attributes = file.attributes();
  if (d.z0.rows() != d.c.rows() || d.u_star.rows() != d.c.rows() ||
      d.objective.size() != d.c.rows() || d.iterations.size() != d.c.rows())
    throw InputError(path + ": datasets differ in length");
  const auto stored = d.attributes.find("checksum");
  if (stored == d.attributes.end())
    throw InputError(path +
                     ": dataset has no checksum attribute (written by an older Talon? "
                     "regenerate it with talon dataset offline)");
  if (stored->second != d.checksum())
    throw InputError(
        fmt::format("{}: checksum mismatch (stored {}, content {}): the file is "
                    "corrupt",
                    path, stored->second, d.checksum()));
  const auto data_hash = d.attributes.find("data_hash");
  if (data_hash != d.attributes.end() && data_hash->second != d.hash())
    throw InputError(fmt::format("{}: data_hash attribute {} does not match the rows ({})", path,
                                 data_hash->second, d.hash()));
  const std::string bad = d.problem();
  if (!bad.empty()) throw InputError(path + ": " + bad);
  return d;
}

std::string TrajectoryDataset::problem() const {
  auto nonFinite = [](const MatX& m) -> Eigen::Index {
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      if (!m.row(r).allFinite()) return r;
    return -1;
  };
  for (const auto& [name, m] :
       {std::pair<const char*, const MatX*>{"c", &c}, {"z0", &z0}, {"u_star", &u_star}}) {
    const Eigen::Index r = nonFinite(*m);
    if (r >= 0) return fmt::format("row {} of '{}' has non-finite values", r, name);
  }
  for (Eigen::Index r = 0; r < objective.size(); ++r)
    if (!std::isfinite(objective[r])) return fmt::format("row {} of 'J' is not finite", r);
  if (z0.cols() != u_star.cols()) return "'z0' and 'u_star' differ in width";
  return "";
}

std::string TrajectoryDataset::hash() const {
  Checksum sum;
  sum.addRowMajor(c);
  sum.addRowMajor(u_star);
  return sum.hex();
}

std::string TrajectoryDataset::checksum() const {
  Checksum sum;
  for (const MatX* m : {&c, &z0, &u_star}) {
    sum.add(static_cast<double>(m->rows()));
    sum.add(static_cast<double>(m->cols()));
    sum.addRowMajor(*m);
  }
  sum.addRowMajor(objective);
  sum.addRowMajor(iterations.cast<double>());
  for (const auto& [k, v] : attributes)
    if (k != "checksum" && k != "data_hash") {
      sum.add(k);
      sum.add(v);
    }
  return sum.hex();
}

}  // namespace talon::learn
