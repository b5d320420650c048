/// @file
/// Reading and writing the safetensors format (an 8-byte little-endian header length, a JSON
/// header naming each tensor's dtype, shape and byte range plus a "__metadata__" map of strings,
/// then the raw little-endian data), readable from Python with the `safetensors` package.
/// Tensors are stored as F64 (exact: a resumed run must continue from bit-identical weights and
/// normalization); F32 and F64 are read.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "talon/core/types.h"

namespace talon::learn {

/// A named tensor: shape and row-major values.
struct Tensor {
  std::vector<long> shape;     ///< sizes, outermost first
  std::vector<double> values;  ///< row-major
  /// As a (rows x cols) matrix (2-D tensors) or a column vector (1-D).
  MatX matrix() const;
  /// From a matrix (2-D) ...
  static Tensor fromMatrix(const MatX& m);
  /// ... or a vector (1-D).
  static Tensor fromVector(const VecX& v);
};

/// The values a loader accepts in one tensor: finite and within [lo, hi] (documented at the
/// loader; a trained model's weights are O(1), its normalization's spreads O(1e-3..1e3)).
struct ValueRange {
  double lo, hi;
  const char* what;  ///< what the bound protects, for the error ("not a trained prior")
};

/// A safetensors file's content.
struct SafeTensors {
  std::map<std::string, Tensor> tensors;        ///< by name
  std::map<std::string, std::string> metadata;  ///< the "__metadata__" strings

  /// Writes @p path atomically. Throws InputError if it cannot.
  void save(const std::string& path) const;
  /// Writes @p path atomically after @p load_back has read the written bytes from a temporary
  /// beside it (a model's own loader): a model no loader accepts is never written, and the
  /// file at @p path is left as it was. Every trainer saves its models through this.
  void save(const std::string& path,
            const std::function<void(const std::string&)>& load_back) const;
  /// Reads @p path; throws InputError naming the file and what is wrong (truncated, bad
  /// header, out-of-range offsets, unsupported dtype).
  static SafeTensors load(const std::string& path);
  /// Checksum of the tensors (names, shapes, values) and the metadata other than "checksum";
  /// save() stores it in the metadata, load() refuses a file whose content does not match.
  std::string checksum() const;
  /// The tensor @p name; throws InputError naming @p path if absent.
  const Tensor& at(const std::string& name, const std::string& path) const;
  /// The tensor @p name read as a model's loader needs it: its shape is checked against
  /// @p rows x @p cols (@p cols 0: a 1-D tensor of @p rows entries) before any value is read,
  /// then every value against @p range. Throws InputError naming @p path, the tensor and what
  /// differs. Every loader of a model reads its tensors through this.
  MatX read(const std::string& name, const std::string& path, long rows, long cols,
            const ValueRange& range) const;

 private:
  std::string bytes() const;  ///< the file's content
  void parseHeader(const nlohmann::json& header, const std::string& bytes, std::size_t data0,
                   const std::string& path);
};

}  // namespace talon::learn
