#include "talon/critic/labels.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/learn/hdf5_file.h"

namespace talon::critic {

namespace {
constexpr const char* kTag = "talon-labels";  // the file kind in the HDF5 seal

// Every column with its width (0: |z| or the feature count, checked against each other).
struct ColumnSpec {
  const char* name;
  MatX LabelDataset::*member;
  int width;  // > 0 fixed; 0 = |z|; -1 = features; -2 = |c| (6 and the task's entries)
};
constexpr int kConditionWidth = -2;
const std::vector<ColumnSpec>& columns() {
  static const std::vector<ColumnSpec> kColumns = {{"scene", &LabelDataset::scene, 1},
                                                   {"source", &LabelDataset::source, 1},
                                                   {"variant", &LabelDataset::variant, 1},
                                                   {"c", &LabelDataset::c, kConditionWidth},
                                                   {"z0", &LabelDataset::z0, 0},
                                                   {"z_star", &LabelDataset::z_star, 0},
                                                   {"features", &LabelDataset::features, -1},
                                                   {"J", &LabelDataset::objective, 1},
                                                   {"iterations", &LabelDataset::iterations, 1},
                                                   {"planned", &LabelDataset::planned, 1},
                                                   {"passed", &LabelDataset::passed, 1},
                                                   {"usable", &LabelDataset::usable, 1},
                                                   {"labels", &LabelDataset::labels, 3},
                                                   {"failure", &LabelDataset::failure, 1},
                                                   {"draw", &LabelDataset::draw, 6},
                                                   {"sim_seed", &LabelDataset::sim_seed, 2}};
  return kColumns;
}

void appendRows(MatX* to, const MatX& from) {
  const Eigen::Index r = to->rows();
  to->conservativeResize(r + from.rows(), from.cols());
  to->bottomRows(from.rows()) = from;
}

}  // namespace

const char* candidateSourceName(CandidateSource s) {
  switch (s) {
    case CandidateSource::kHeuristic:
      return "heuristic";
    case CandidateSource::kOffline:
      return "offline";
    case CandidateSource::kOnline:
      return "online";
    case CandidateSource::kDeployPerturbation:
      return "deploy_perturbation";
    case CandidateSource::kGaussian:
      return "gaussian";
  }
  return "?";
}

namespace {
int widthOf(const ColumnSpec& col, int z_size, int feature_size, int condition_size) {
  switch (col.width) {
    case 0:
      return z_size;
    case -1:
      return feature_size;
    case kConditionWidth:
      return condition_size;
    default:
      return col.width;
  }
}
}  // namespace

LabelDataset LabelDataset::empty(int z_size, int feature_size, int condition_size) {
  return zeros(0, z_size, feature_size, condition_size);
}

LabelDataset LabelDataset::zeros(int rows, int z_size, int feature_size, int condition_size) {
  TALON_DEMAND(condition_size >= 6, "LabelDataset: a condition has at least 6 entries");
  LabelDataset d;
  for (const ColumnSpec& col : columns())
    (d.*(col.member)).setZero(rows, widthOf(col, z_size, feature_size, condition_size));
  return d;
}

void LabelDataset::append(const LabelDataset& other) {
  for (const ColumnSpec& col : columns()) {
    TALON_DEMAND((this->*(col.member)).cols() == (other.*(col.member)).cols(),
                 "LabelDataset::append: column widths differ");
    appendRows(&(this->*(col.member)), other.*(col.member));
  }
}

std::string LabelDataset::checksum() const {
  Checksum sum;
  for (const ColumnSpec& col : columns()) {
    const MatX& m = this->*(col.member);
    sum.add(col.name);
    sum.add(static_cast<double>(m.rows()));
    sum.add(static_cast<double>(m.cols()));
    sum.addRowMajor(m);
  }
  for (const auto& [k, v] : attributes)
    if (k != "checksum" && k != "data_hash") {
      sum.add(k);
      sum.add(v);
    }
  return sum.hex();
}

std::string LabelDataset::hash() const {
  Checksum sum;
  for (const MatX* m : {&c, &z_star, &labels, &scene})
    sum.addRowMajor(*m);
  return sum.hex();
}

VecX LabelDataset::deployCalls() const {
  VecX call(size());
  for (int i = 0; i < size(); ++i) {
    const auto s = static_cast<CandidateSource>(std::lround(source(i)));
    call[i] = s == CandidateSource::kOnline               ? 0.0
              : s == CandidateSource::kDeployPerturbation ? variant(i)
                                                          : -1.0;
  }
  return call;
}

void LabelDataset::save(const std::string& path) const {
  std::map<std::string, const MatX*> arrays;
  for (const ColumnSpec& col : columns()) {
    TALON_DEMAND((this->*(col.member)).rows() == size(), "LabelDataset: columns differ in length");
    arrays[col.name] = &(this->*(col.member));
  }
  std::map<std::string, std::string> attrs;
  for (const auto& [k, v] : attributes)
    if (k != "data_hash" && k != "checksum") attrs[k] = v;
  attrs["data_hash"] = hash();
  attrs["checksum"] = checksum();
  learn::hdf5::write(path, kTag, arrays, attrs);
}

LabelDataset LabelDataset::load(const std::string& path) {
  const learn::hdf5::Reader file(path, kTag, "collect it again with talon dataset critic");
  LabelDataset d;
  for (const ColumnSpec& col : columns())
    d.*(col.member) = file.matrix(col.name, col.width > 0 ? col.width : 0);
  d.attributes = file.attributes();
  const Eigen::Index n = d.scene.rows();
  for (const ColumnSpec& col : columns())
    if ((d.*(col.member)).rows() != n) throw InputError(path + ": columns differ in length");
  if (d.z0.cols() != d.z_star.cols())
    throw InputError(path + ": 'z0' and 'z_star' differ in width");
  if (d.c.cols() < 6) throw InputError(path + ": 'c' has fewer than 6 columns (start, end)");
  const auto stored = d.attributes.find("checksum");
  if (stored == d.attributes.end()) throw InputError(path + ": no checksum attribute");
  if (stored->second != d.checksum())
    throw InputError(
        fmt::format("{}: checksum mismatch (stored {}, content {}): the file is corrupt", path,
                    stored->second, d.checksum()));
  for (const ColumnSpec& col : columns())
    if (!(d.*(col.member)).allFinite())
      throw InputError(fmt::format("{}: '{}' has non-finite values", path, col.name));
  // The failure codes the file names (its attribute failure_names, one "code=name" per comma).
  int failure_codes = 0;
  if (const auto names = d.attributes.find("failure_names"); names != d.attributes.end())
    failure_codes =
        1 + static_cast<int>(std::count(names->second.begin(), names->second.end(), ','));
  else
    throw InputError(path +
                     ": no failure_names attribute (collect it again with talon dataset "
                     "critic)");
  const int flown_failures = failure_codes - 1;  // after -1=not_flown
  auto flag = [](double v) { return v == 0.0 || v == 1.0; };
  for (Eigen::Index r = 0; r < n; ++r) {
    const bool ok = flag(d.planned(r)) && flag(d.passed(r)) && flag(d.usable(r)) &&
                    flag(d.labels(r, 0)) && flag(d.labels(r, 1)) && flag(d.labels(r, 2)) &&
                    d.source(r) >= 0 && d.source(r) < kCandidateSources &&
                    d.failure(r) >= kNotFlownCode && d.failure(r) < flown_failures &&
                    d.failure(r) == std::floor(d.failure(r)) && d.scene(r) >= 0 &&
                    d.scene(r) == std::floor(d.scene(r));
    if (!ok) throw InputError(fmt::format("{}: row {} has values outside their ranges", path, r));
  }
  return d;
}

}  // namespace talon::critic
