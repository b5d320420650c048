#include "talon/learn/dataset.h"

#include <fmt/format.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"

namespace talon::learn {

namespace {
void writeMatrix(hid_t file, const char* name, const MatX& m) {
  const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  std::vector<double> rowmajor(m.size());
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      rowmajor[r * m.cols() + c] = m(r, c);
  const hid_t space = H5Screate_simple(m.cols() == 1 ? 1 : 2, dims, nullptr);
  const hid_t set =
      H5Dcreate2(file, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rowmajor.data());
  H5Dclose(set);
  H5Sclose(space);
}

std::string storageProblem(hid_t set, hsize_t values) {
  std::string problem;
  const hid_t type = H5Dget_type(set);
  if (type < 0 || H5Tget_class(type) != H5T_FLOAT || H5Tget_size(type) != 8)
    problem = "is not an array of 8-byte floats";
  if (type >= 0) H5Tclose(type);
  if (!problem.empty()) return problem;
  const hid_t create = H5Dget_create_plist(set);
  if (create < 0) return "has no readable storage properties";
  if (H5Pget_layout(create) != H5D_CONTIGUOUS || H5Pget_nfilters(create) != 0)
    problem = "is not stored contiguously without filters (not written by Talon)";
  H5Pclose(create);
  if (!problem.empty()) return problem;
  if (values > 0 && H5Dget_storage_size(set) != values * 8)
    return "has storage of another size than its shape";
  return "";
}

MatX readMatrix(hid_t file, const char* name, const std::string& path, int cols) {
  if (H5Lexists(file, name, H5P_DEFAULT) <= 0)
    throw InputError(path + ": dataset has no '" + name + "'");
  const hid_t set = H5Dopen2(file, name, H5P_DEFAULT);
  if (set < 0) throw InputError(path + ": '" + std::string(name) + "' cannot be opened");
  const hid_t space = H5Dget_space(set);
  if (space < 0) {
    H5Dclose(set);
    throw InputError(path + ": '" + std::string(name) + "' has no readable shape");
  }
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  if (rank < 1 || rank > 2 || (cols > 0 && static_cast<int>(rank == 1 ? 1 : dims[1]) != cols)) {
    H5Sclose(space);
    H5Dclose(set);
    throw InputError(fmt::format("{}: '{}' should have {} columns", path, name, cols));
  }
  const hsize_t c = rank == 1 ? 1 : dims[1];
  // Only what save() writes: contiguous, unfiltered IEEE doubles whose storage holds exactly
  // the array (libhdf5 allocates what a crafted chunked or odd-typed dataset claims).
  const std::string layout_problem = storageProblem(set, dims[0] * c);
  if (!layout_problem.empty()) {
    H5Sclose(space);
    H5Dclose(set);
    throw InputError(fmt::format("{}: '{}' {}", path, name, layout_problem));
  }
  if (dims[0] > 100000000ull || c > 10000 || dims[0] * c > 200000000ull) {
    H5Sclose(space);
    H5Dclose(set);
    throw InputError(
        fmt::format("{}: '{}' is {} x {}, larger than any Talon dataset", path, name, dims[0], c));
  }
  std::vector<double> data(dims[0] * c);
  const herr_t read =
      data.empty() ? 0
                   : H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Sclose(space);
  H5Dclose(set);
  if (read < 0)
    throw InputError(fmt::format("{}: '{}' cannot be read (corrupt file?)", path, name));
  MatX m(dims[0], c);
  for (hsize_t r = 0; r < dims[0]; ++r)
    for (hsize_t k = 0; k < c; ++k)
      m(r, k) = data[r * c + k];
  return m;
}

void writeAttribute(hid_t file, const std::string& key, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(1, value.size()));
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr = H5Acreate2(file, key.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attr, type, value.empty() ? " " : value.c_str());
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

herr_t collectAttribute(hid_t location, const char* name, const H5A_info_t*, void* out) {
  auto* attrs = static_cast<std::map<std::string, std::string>*>(out);
  const hid_t attr = H5Aopen(location, name, H5P_DEFAULT);
  if (attr < 0) return -1;
  const hid_t type = H5Aget_type(attr);
  herr_t status = type < 0 ? -1 : 0;
  if (status == 0 && H5Tget_class(type) == H5T_STRING && !H5Tis_variable_str(type)) {
    const std::size_t n = H5Tget_size(type);
    if (n == 0 || n > (1u << 20)) {
      status = -1;
    } else {
      std::string value(n + 1, '\0');
      const hid_t mem = H5Tcopy(H5T_C_S1);
      H5Tset_size(mem, n);
      if (H5Aread(attr, mem, value.data()) < 0) status = -1;
      H5Tclose(mem);
      value.resize(std::strlen(value.c_str()));
      (*attrs)[name] = value;
    }
  }
  if (type >= 0) H5Tclose(type);
  H5Aclose(attr);
  return status;
}

// The HDF5 user block (bytes HDF5 itself skips) holds "talon-dataset <checksum>\n" over every
// byte after it: a file is checked whole before libhdf5 parses any of it (h5py reads such
// files unchanged).
constexpr hsize_t kUserBlockBytes = 512;
constexpr const char* kSealTag = "talon-dataset ";

bool sealFile(const std::string& path) {
  std::string bytes;
  try {
    bytes = readFile(path);
  } catch (const InputError&) {
    return false;
  }
  if (bytes.size() <= kUserBlockBytes) return false;
  Checksum sum;
  sum.add(bytes.data() + kUserBlockBytes, bytes.size() - kUserBlockBytes);
  std::string seal = std::string(kSealTag) + sum.hex() + "\n";
  seal.resize(kUserBlockBytes, '\0');
  std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
  out.seekp(0);
  out.write(seal.data(), static_cast<std::streamsize>(seal.size()));
  out.flush();
  return static_cast<bool>(out);
}

void checkSeal(const std::string& path) {
  const std::string bytes = readFile(path);
  const std::string tag(kSealTag);
  if (bytes.size() <= kUserBlockBytes || bytes.compare(0, tag.size(), tag) != 0)
    throw InputError(path +
                     ": not a Talon dataset (no file checksum in its first 512 bytes; "
                     "written by an older Talon? regenerate it with talon dataset offline)");
  Checksum sum;
  sum.add(bytes.data() + kUserBlockBytes, bytes.size() - kUserBlockBytes);
  const std::size_t end = bytes.find('\n', tag.size());
  const std::string stored =
      end == std::string::npos || end > 128 ? "" : bytes.substr(tag.size(), end - tag.size());
  if (stored != sum.hex())
    throw InputError(
        fmt::format("{}: file checksum mismatch (stored '{}', content {}): the file "
                    "is corrupt or truncated",
                    path, stored.substr(0, 40), sum.hex()));
}
}  // namespace

TrajectoryDataset TrajectoryDataset::empty(int z_size) {
  TrajectoryDataset d;
  d.c.resize(0, 6);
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
  const std::string tmp = temporaryFileFor(path);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t create = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_userblock(create, kUserBlockBytes);  // reserved for the file checksum, see sealFile
  const hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, create, H5P_DEFAULT);
  H5Pclose(create);
  if (file < 0) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write");
  }
  writeMatrix(file, "c", c);
  writeMatrix(file, "z0", z0);
  writeMatrix(file, "u_star", u_star);
  writeMatrix(file, "J", objective);
  writeMatrix(file, "iterations", iterations.cast<double>());
  for (const auto& [k, v] : attributes)
    if (k != "data_hash" && k != "checksum") writeAttribute(file, k, v);
  writeAttribute(file, "data_hash", hash());
  writeAttribute(file, "checksum", checksum());
  if (H5Fclose(file) < 0 || !sealFile(tmp)) {
    std::remove(tmp.c_str());
    throw InputError(path + ": write failed (disk full?)");
  }
  commitTemporaryFile(tmp, path);
}

TrajectoryDataset TrajectoryDataset::load(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  checkSeal(path);  // libhdf5 is not robust to corrupt files: they never reach it
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path + ": not an HDF5 dataset (or missing)");
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) throw InputError(path + ": cannot open");
  TrajectoryDataset d;
  try {
    d.c = readMatrix(file, "c", path, 6);
    d.z0 = readMatrix(file, "z0", path, 0);  // |z| columns (any layout)
    d.u_star = readMatrix(file, "u_star", path, static_cast<int>(d.z0.cols()));
    d.objective = readMatrix(file, "J", path, 1);
    d.iterations = readMatrix(file, "iterations", path, 1).col(0).cast<int>();
    H5Aiterate2(file, H5_INDEX_NAME, H5_ITER_INC, nullptr, collectAttribute, &d.attributes);
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  H5Fclose(file);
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

namespace {
void mixRows(Checksum* sum, const MatX& m) {
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index k = 0; k < m.cols(); ++k)
      sum->add(m(r, k));
}
}  // namespace

std::string TrajectoryDataset::hash() const {
  Checksum sum;
  mixRows(&sum, c);
  mixRows(&sum, u_star);
  return sum.hex();
}

std::string TrajectoryDataset::checksum() const {
  Checksum sum;
  for (const MatX* m : {&c, &z0, &u_star}) {
    sum.add(static_cast<double>(m->rows()));
    sum.add(static_cast<double>(m->cols()));
    mixRows(&sum, *m);
  }
  mixRows(&sum, objective);
  mixRows(&sum, iterations.cast<double>());
  for (const auto& [k, v] : attributes)
    if (k != "checksum" && k != "data_hash") {
      sum.add(k);
      sum.add(v);
    }
  return sum.hex();
}

}  // namespace talon::learn
