#include "talon/learn/safetensors.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "talon/core/checksum.h"
#include "talon/core/error.h"
#include "talon/core/file_io.h"
#include "talon/core/json_error.h"

namespace talon::learn {

MatX Tensor::matrix() const {
  if (shape.size() == 1) return Eigen::Map<const VecX>(values.data(), shape[0]);
  TALON_DEMAND(shape.size() == 2, "matrix() needs a 1-D or 2-D tensor");
  MatX m(shape[0], shape[1]);
  for (long r = 0; r < shape[0]; ++r)
    for (long c = 0; c < shape[1]; ++c)
      m(r, c) = values[r * shape[1] + c];
  return m;
}

Tensor Tensor::fromMatrix(const MatX& m) {
  Tensor t;
  t.shape = {static_cast<long>(m.rows()), static_cast<long>(m.cols())};
  t.values.resize(m.size());
  for (long r = 0; r < m.rows(); ++r)
    for (long c = 0; c < m.cols(); ++c)
      t.values[r * m.cols() + c] = m(r, c);
  return t;
}

Tensor Tensor::fromVector(const VecX& v) {
  Tensor t;
  t.shape = {static_cast<long>(v.size())};
  t.values.assign(v.data(), v.data() + v.size());
  return t;
}

std::string SafeTensors::checksum() const {
  Checksum sum;
  for (const auto& [name, t] : tensors) {
    sum.add(name);
    for (long n : t.shape)
      sum.add(static_cast<double>(n));
    for (double v : t.values)
      sum.add(v);
  }
  for (const auto& [k, v] : metadata)
    if (k != "checksum") {
      sum.add(k);
      sum.add(v);
    }
  return sum.hex();
}

std::string SafeTensors::bytes() const {
  nlohmann::ordered_json header;
  header["__metadata__"] = metadata;
  header["__metadata__"]["checksum"] = checksum();
  std::string data;
  for (const auto& [name, t] : tensors) {
    const std::size_t begin = data.size();
    for (double v : t.values)
      data.append(reinterpret_cast<const char*>(&v), sizeof v);
    header[name] = {{"dtype", "F64"}, {"shape", t.shape}, {"data_offsets", {begin, data.size()}}};
  }
  std::string text = header.dump();
  while ((text.size() + 8) % 8 != 0)
    text += ' ';  // align the data to 8 bytes
  std::string out(8, '\0');
  const std::uint64_t n = text.size();
  for (int i = 0; i < 8; ++i)
    out[i] = static_cast<char>((n >> (8 * i)) & 0xFF);
  return out + text + data;
}

void SafeTensors::save(const std::string& path) const {
  writeFileAtomic(path, bytes());
}

void SafeTensors::save(const std::string& path,
                       const std::function<void(const std::string&)>& load_back) const {
  const std::string tmp = temporaryFileFor(path);
  try {
    writeFileAtomic(tmp, bytes());
    load_back(tmp);
  } catch (const InputError& e) {
    std::remove(tmp.c_str());
    throw InputError(
        fmt::format("{}: not written: the model does not load back ({})", path, e.what()));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  commitTemporaryFile(tmp, path);
}

SafeTensors SafeTensors::load(const std::string& path) {
  const std::string bytes = readFile(path);
  auto bad = [&](const std::string& why) {
    return InputError(path + ": not a valid safetensors model (" + why + ")");
  };
  if (bytes.size() < 8) throw bad("file shorter than its 8-byte header length");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i)
    n |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8) throw bad("header length beyond the end of the file");
  nlohmann::json header;
  try {
    header = parseJson(std::string_view(bytes).substr(8, n));
  } catch (const nlohmann::json::exception& e) {
    throw bad("header is not JSON: " + jsonError(e));
  }
  if (!header.is_object()) throw bad("header is not a JSON object");
  const std::size_t data0 = 8 + n;
  SafeTensors st;
  try {
    st.parseHeader(header, bytes, data0, path);
  } catch (const nlohmann::json::exception& e) {
    throw bad(std::string("header has a field of the wrong type: ") + e.what());
  }
  const auto stored = st.metadata.find("checksum");
  if (stored == st.metadata.end())
    throw bad("no checksum in its metadata (written by an older Talon? retrain it)");
  if (stored->second != st.checksum())
    throw InputError(
        fmt::format("{}: checksum mismatch (stored {}, content {}): the file is "
                    "corrupt",
                    path, stored->second, st.checksum()));
  return st;
}

void SafeTensors::parseHeader(const nlohmann::json& header, const std::string& bytes,
                              std::size_t data0, const std::string& path) {
  auto bad = [&](const std::string& why) {
    return InputError(path + ": not a valid safetensors model (" + why + ")");
  };
  SafeTensors& st = *this;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (it.key() == "__metadata__") {
      if (!it->is_object()) throw bad("__metadata__ is not an object");
      for (auto m = it->begin(); m != it->end(); ++m) {
        if (!m->is_string()) throw bad("metadata value '" + m.key() + "' is not a string");
        st.metadata[m.key()] = m->get<std::string>();
      }
      continue;
    }
    const auto& t = *it;
    if (!t.is_object()) throw bad("tensor '" + it.key() + "' is not an object");
    if (!t.contains("dtype") || !t.contains("shape") || !t.contains("data_offsets"))
      throw bad("tensor '" + it.key() + "' lacks dtype, shape or data_offsets");
    const std::string dtype = t["dtype"].get<std::string>();
    const std::size_t width = dtype == "F32" ? 4 : dtype == "F64" ? 8 : 0;
    if (width == 0) throw bad("tensor '" + it.key() + "' has unsupported dtype " + dtype);
    Tensor tensor;
    long count = 1;
    if (!t["shape"].is_array() || t["shape"].size() > 2)
      throw bad("tensor '" + it.key() + "' shape is not a list of at most 2 sizes");
    for (const auto& s : t["shape"]) {
      if (!s.is_number_integer())
        throw bad("tensor '" + it.key() + "' has a size that is not an integer");
      tensor.shape.push_back(s.get<long>());
      if (tensor.shape.back() < 0 || tensor.shape.back() > (1L << 24))
        throw bad("tensor '" + it.key() + "' has a negative or huge size");
      count *= tensor.shape.back();
    }
    if (tensor.shape.empty()) throw bad("tensor '" + it.key() + "' has no shape");
    if (!t["data_offsets"].is_array() || t["data_offsets"].size() != 2 ||
        !t["data_offsets"][0].is_number_unsigned() || !t["data_offsets"][1].is_number_unsigned())
      throw bad("tensor '" + it.key() + "' data_offsets is not [begin, end]");
    const std::size_t begin = t["data_offsets"][0].get<std::size_t>(),
                      end = t["data_offsets"][1].get<std::size_t>();
    const std::size_t available = bytes.size() - data0;
    if (end < begin || end > available || end - begin != static_cast<std::size_t>(count) * width)
      throw bad(fmt::format("tensor '{}' data range [{}, {}) does not fit its shape or the file",
                            it.key(), begin, end));
    tensor.values.resize(count);
    for (long i = 0; i < count; ++i) {
      if (width == 4) {
        float f;
        std::memcpy(&f, bytes.data() + data0 + begin + 4 * i, 4);
        tensor.values[i] = f;
      } else {
        std::memcpy(&tensor.values[i], bytes.data() + data0 + begin + 8 * i, 8);
      }
    }
    st.tensors[it.key()] = std::move(tensor);
  }
}

const Tensor& SafeTensors::at(const std::string& name, const std::string& path) const {
  const auto it = tensors.find(name);
  if (it == tensors.end()) throw InputError(path + ": model has no tensor '" + name + "'");
  return it->second;
}

MatX SafeTensors::read(const std::string& name, const std::string& path, long rows, long cols,
                       const ValueRange& range) const {
  const Tensor& t = at(name, path);
  const std::vector<long> expected =
      cols == 0 ? std::vector<long>{rows} : std::vector<long>{rows, cols};
  if (t.shape != expected) {
    auto text = [](const std::vector<long>& shape) {
      return fmt::format("[{}]", fmt::join(shape, ", "));
    };
    throw InputError(fmt::format("{}: tensor '{}' has shape {}, the architecture needs {}", path,
                                 name, text(t.shape), text(expected)));
  }
  for (std::size_t i = 0; i < t.values.size(); ++i) {
    const double v = t.values[i];
    if (!std::isfinite(v))
      throw InputError(
          fmt::format("{}: tensor '{}' entry {} is not finite ({})", path, name, i, v));
    if (v < range.lo || v > range.hi)
      throw InputError(fmt::format("{}: tensor '{}' entry {} is {:.6g}, outside [{:g}, {:g}] ({})",
                                   path, name, i, v, range.lo, range.hi, range.what));
  }
  return t.matrix();
}

}  // namespace talon::learn
