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

// Every libhdf5 call's status is checked; a failure throws and leaves nothing on disk (the file
// is built in memory, see write()).
void demand(bool ok, const std::string& path, const std::string& what) {
  if (!ok) throw InputError(path + ": cannot write " + what + " (libhdf5 refused it)");
}

// Closes an HDF5 handle when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void writeMatrix(hid_t file, const std::string& path, const std::string& name, const MatX& m) {
  const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
  std::vector<double> rowmajor(m.size());
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      rowmajor[r * m.cols() + c] = m(r, c);
  const Handle space(H5Screate_simple(m.cols() == 1 ? 1 : 2, dims, nullptr), H5Sclose);
  demand(space.ok(), path, "the shape of '" + name + "'");
  const Handle set(H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose);
  demand(set.ok(), path, "'" + name + "'");
  demand(
      H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rowmajor.data()) >= 0,
      path, "the values of '" + name + "'");
}

void writeAttribute(hid_t file, const std::string& path, const std::string& key,
                    const std::string& value) {
  const Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  demand(type.ok() && H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())) >= 0, path,
         "the type of attribute '" + key + "'");
  const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  const Handle attr(
      H5Acreate2(file, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  demand(space.ok() && attr.ok() &&
             H5Awrite(attr.get(), type.get(), value.empty() ? " " : value.c_str()) >= 0,
         path, "attribute '" + key + "'");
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

// Writes "<tag> <checksum>\n" over the user block of the file image @p bytes.
void seal(std::string* bytes, const std::string& tag) {
  Checksum sum;
  sum.add(bytes->data() + kUserBlockBytes, bytes->size() - kUserBlockBytes);
  std::string head = tag + " " + sum.hex() + "\n";
  head.resize(kUserBlockBytes, '\0');
  bytes->replace(0, kUserBlockBytes, head);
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
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  // The file is built in memory (libhdf5's core driver, no backing store) and written by
  // writeFileAtomic: a full disk fails that one checked write, removes the partial temporary
  // and leaves libhdf5 with nothing open (a failed H5Fclose on a full disk kept the file open
  // and crashed at exit).
  std::string bytes;
  {
    const Handle create(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
    const Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    demand(create.ok() && access.ok() &&
               H5Pset_userblock(create.get(), kUserBlockBytes) >= 0 &&  // the seal, see seal()
               H5Pset_fapl_core(access.get(), 1 << 20, 0) >= 0,
           path, "(file properties)");
    // The name is only a label: with no backing store the core driver never touches the disk.
    const Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, create.get(), access.get()), H5Fclose);
    demand(file.ok(), path, "(in-memory file)");
    for (const auto& [name, m] : arrays)
      writeMatrix(file.get(), path, name, *m);
    for (const auto& [k, v] : attributes)
      writeAttribute(file.get(), path, k, v);
    demand(H5Fflush(file.get(), H5F_SCOPE_GLOBAL) >= 0, path, "(flush)");
    // The image starts at the superblock: the user block (HDF5's base address) goes before it.
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    demand(size > 0, path, "(file image)");
    bytes.assign(kUserBlockBytes + static_cast<std::size_t>(size), '\0');
    demand(H5Fget_file_image(file.get(), bytes.data() + kUserBlockBytes,
                             static_cast<std::size_t>(size)) == size,
           path, "(file image)");
  }
  seal(&bytes, tag);
  writeFileAtomic(path, bytes);  // InputError "write failed (disk full ...)"; nothing left behind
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
  // libhdf5 1.10 lists attributes by first decoding them all into a table; when one of them
  // cannot be decoded it frees the table's uninitialised entries (H5A__attr_release_table,
  // seen by valgrind), and a forged file (a flipped byte, re-sealed) crashed `train critic`.
  // H5Aexists decodes every attribute message one by one without that table and fails
  // cleanly, so it runs first with a name that no file has.
  if (H5Aexists(file_, "talon: no attribute has this name") != 0)
    throw InputError(path_ + ": its attributes cannot be read (corrupt file?)");
  std::map<std::string, std::string> attrs;
  if (H5Aiterate2(file_, H5_INDEX_NAME, H5_ITER_INC, nullptr, collectAttribute, &attrs) < 0)
    throw InputError(path_ + ": its attributes cannot be read (corrupt file?)");
  return attrs;
}

}  // namespace talon::learn::hdf5
