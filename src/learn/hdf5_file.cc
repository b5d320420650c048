#include "talon/learn/hdf5_file.h"

#include <fmt/format.h>
#include <hdf5.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"

namespace talon::learn::hdf5 {

namespace {
// The HDF5 user block (bytes HDF5 itself skips) holds "<tag> <checksum>\n" over every byte
// after it (h5py reads such files unchanged).
constexpr hsize_t kUserBlockBytes = 512;

void writeMatrix(hid_t file, const std::string& name, const MatX& m) {
  const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  std::vector<double> rowmajor(m.size());
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      rowmajor[r * m.cols() + c] = m(r, c);
  const hid_t space = H5Screate_simple(m.cols() == 1 ? 1 : 2, dims, nullptr);
  const hid_t set =
      H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rowmajor.data());
  H5Dclose(set);
  H5Sclose(space);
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

bool sealFile(const std::string& path, const std::string& tag) {
  std::string bytes;
  try {
    bytes = readFile(path);
  } catch (const InputError&) {
    return false;
  }
  if (bytes.size() <= kUserBlockBytes) return false;
  Checksum sum;
  sum.add(bytes.data() + kUserBlockBytes, bytes.size() - kUserBlockBytes);
  std::string seal = tag + " " + sum.hex() + "\n";
  seal.resize(kUserBlockBytes, '\0');
  std::fstream out(path, std::ios::binary | std::ios::in | std::ios::out);
  out.seekp(0);
  out.write(seal.data(), static_cast<std::streamsize>(seal.size()));
  out.flush();
  return static_cast<bool>(out);
}

void checkSeal(const std::string& path, const std::string& tag, const std::string& hint) {
  const std::string bytes = readFile(path);
  const std::string head = tag + " ";
  if (bytes.size() <= kUserBlockBytes || bytes.compare(0, head.size(), head) != 0)
    throw InputError(fmt::format(
        "{}: not a {} file (no '{}' checksum in its first 512 bytes; written by an older "
        "Talon or another program? {})",
        path, tag, tag, hint));
  Checksum sum;
  sum.add(bytes.data() + kUserBlockBytes, bytes.size() - kUserBlockBytes);
  const std::size_t end = bytes.find('\n', head.size());
  const std::string stored =
      end == std::string::npos || end > 128 ? "" : bytes.substr(head.size(), end - head.size());
  if (stored != sum.hex())
    throw InputError(
        fmt::format("{}: file checksum mismatch (stored '{}', content {}): the file "
                    "is corrupt or truncated",
                    path, stored.substr(0, 40), sum.hex()));
}
}  // namespace

void write(const std::string& path, const std::string& tag,
           const std::map<std::string, const MatX*>& arrays,
           const std::map<std::string, std::string>& attributes) {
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
  for (const auto& [name, m] : arrays)
    writeMatrix(file, name, *m);
  for (const auto& [k, v] : attributes)
    writeAttribute(file, k, v);
  if (H5Fclose(file) < 0 || !sealFile(tmp, tag)) {
    std::remove(tmp.c_str());
    throw InputError(path + ": write failed (disk full?)");
  }
  commitTemporaryFile(tmp, path);
}

Reader::Reader(const std::string& path, const std::string& tag, const std::string& hint)
    : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  checkSeal(path, tag, hint);  // libhdf5 is not robust to corrupt files: they never reach it
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path + ": not an HDF5 file (or missing)");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw InputError(path + ": cannot open");
}

Reader::~Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool Reader::has(const std::string& name) const {
  return H5Lexists(file_, name.c_str(), H5P_DEFAULT) > 0;
}

MatX Reader::matrix(const std::string& name_text, int cols) const {
  const char* name = name_text.c_str();
  const std::string& path = path_;
  if (!has(name_text)) throw InputError(path + ": file has no '" + name_text + "'");
  const hid_t set = H5Dopen2(file_, name, H5P_DEFAULT);
  if (set < 0) throw InputError(path + ": '" + name_text + "' cannot be opened");
  const hid_t space = H5Dget_space(set);
  if (space < 0) {
    H5Dclose(set);
    throw InputError(path + ": '" + name_text + "' has no readable shape");
  }
  hsize_t dims[2] = {0, 1};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  if (rank < 1 || rank > 2 || (cols > 0 && static_cast<int>(rank == 1 ? 1 : dims[1]) != cols)) {
    H5Sclose(space);
    H5Dclose(set);
    throw InputError(fmt::format("{}: '{}' should have {} columns", path, name, cols));
  }
  const hsize_t c = rank == 1 ? 1 : dims[1];
  // Only what write() writes: contiguous, unfiltered IEEE doubles whose storage holds exactly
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
        fmt::format("{}: '{}' is {} x {}, larger than any Talon file", path, name, dims[0], c));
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

std::map<std::string, std::string> Reader::attributes() const {
  std::map<std::string, std::string> attrs;
  H5Aiterate2(file_, H5_INDEX_NAME, H5_ITER_INC, nullptr, collectAttribute, &attrs);
  return attrs;
}

}  // namespace talon::learn::hdf5
