#include "talon/learn/mlp.h"

#include <fmt/format.h>

#include <sstream>

#include "talon/core/error.h"
#include "talon/core/parse.h"

namespace talon::learn {

Mlp::Mlp(std::vector<Layer> layers) : layers_(std::move(layers)) {
  if (layers_.empty()) throw InputError("an MLP needs at least one layer");
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    if (layers_[i].bias.size() != layers_[i].weight.rows())
      throw InputError(fmt::format("MLP layer {}: bias has {} entries for {} outputs", i,
                                   layers_[i].bias.size(), layers_[i].weight.rows()));
    if (i > 0 && layers_[i].weight.cols() != layers_[i - 1].weight.rows())
      throw InputError(fmt::format("MLP layer {} takes {} inputs but layer {} gives {}", i,
                                   layers_[i].weight.cols(), i - 1, layers_[i - 1].weight.rows()));
  }
  for (const Layer& l : layers_) {
    weight_f_.push_back(l.weight.cast<float>());
    bias_f_.push_back(l.bias.cast<float>());
  }
}

VecX Mlp::forward(const VecX& x) const {
  Eigen::VectorXf h = x.cast<float>();
  for (std::size_t i = 0; i < weight_f_.size(); ++i) {
    Eigen::VectorXf next = bias_f_[i];
    next.noalias() += weight_f_[i] * h;
    if (i + 1 < weight_f_.size()) next = next.cwiseMax(0.0f);
    h.swap(next);
  }
  return h.cast<double>();
}

VecX Mlp::forward(const VecX& x, MatX* jacobian) const {
  VecX h = x;
  MatX jac = MatX::Identity(x.size(), x.size());
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    h = layers_[i].weight * h + layers_[i].bias;
    jac = layers_[i].weight * jac;
    if (i + 1 < layers_.size()) {
      for (Eigen::Index k = 0; k < h.size(); ++k)
        if (h[k] <= 0.0) {
          h[k] = 0.0;
          jac.row(k).setZero();
        }
    }
  }
  *jacobian = jac;
  return h;
}

std::string Mlp::architecture() const {
  std::string s = std::to_string(inputSize());
  for (const Layer& l : layers_)
    s += "-" + std::to_string(l.weight.rows());
  return s;
}

long Mlp::parameterCount() const {
  long n = 0;
  for (const Layer& l : layers_)
    n += l.weight.size() + l.bias.size();
  return n;
}

std::vector<int> parseArchitecture(const std::string& text) {
  std::vector<int> sizes;
  const std::string bad =
      "architecture '" + text + "' is not like 6-256-512-256-36 (sizes 1 to 65536)";
  // getline drops an empty last part ("6-36-"): a separator must be followed by a size.
  if (text.empty() || text.back() == '-') throw InputError(bad);
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, '-')) {
    if (part.find_first_of("+- \t") != std::string::npos) throw InputError(bad);
    try {
      sizes.push_back(static_cast<int>(parseInteger(part, "architecture", 1, 65536)));
    } catch (const InputError&) {
      throw InputError(bad);
    }
  }
  if (sizes.size() > 64) throw InputError("architecture '" + text + "' has more than 64 layers");
  if (sizes.size() < 2) throw InputError("architecture '" + text + "' needs at least two sizes");
  return sizes;
}

}  // namespace talon::learn
