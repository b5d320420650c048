/// @file
/// The one HDF5 format Talon writes (readable from Python with h5py): named 1-D or 2-D arrays of
/// 8-byte floats, stored contiguously and unfiltered, plus string attributes, in a file whose
/// 512-byte user block holds a checksum of every byte after it ("<tag> fnv1a64:...").
/// A file is checked whole before libhdf5 parses any of it (libhdf5 is not robust to corrupt
/// files), and only arrays of exactly the layout written here are read back. Used by the
/// trajectory datasets and the critic's label datasets.
#pragma once

#include <map>
#include <string>

#include "talon/core/types.h"

namespace talon::learn::hdf5 {

/// Writes @p arrays (1-D when a matrix has one column) and @p attributes to @p path atomically
/// (a temporary file next to it, sealed, then renamed); @p tag names the kind of file in the
/// seal (e.g. "talon-dataset"). Throws InputError if it cannot.
void write(const std::string& path, const std::string& tag,
           const std::map<std::string, const MatX*>& arrays,
           const std::map<std::string, std::string>& attributes);

/// A sealed Talon HDF5 file opened for reading (closed by the destructor).
class Reader {
 public:
  /// Checks the seal written with @p tag, then opens the file; throws InputError naming the
  /// file (missing, truncated, corrupt, not a Talon file of this kind). @p hint says how to
  /// make the file again (e.g. "regenerate it with talon dataset offline").
  Reader(const std::string& path, const std::string& tag, const std::string& hint);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// True when the file has an array @p name.
  bool has(const std::string& name) const;
  /// Array @p name (rows x cols; 1-D arrays are one column). @p cols > 0 demands that width.
  /// Throws InputError when it is missing, has another width or another storage layout.
  MatX matrix(const std::string& name, int cols) const;
  /// Every string attribute of the file.
  std::map<std::string, std::string> attributes() const;

 private:
  std::string path_;
  long long file_ = -1;  // hid_t
};

}  // namespace talon::learn::hdf5
