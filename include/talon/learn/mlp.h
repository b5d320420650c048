/// @file
/// A multilayer perceptron for inference in Eigen, with the Jacobian of its output with
/// respect to its input (the optimizer never calls LibTorch at run time).
/// Hidden layers use ReLU; the output layer is linear. Dropout is a training-time concept and
/// is absent here (evaluation mode).
#pragma once

#include <string>
#include <vector>

#include "talon/core/types.h"

namespace talon::learn {

/// One affine layer y = W x + b.
struct Layer {
  MatX weight;  ///< (out x in)
  VecX bias;    ///< (out)
};

/// The network. Immutable; forward() allocates small temporaries only.
class Mlp {
 public:
  Mlp() = default;
  /// Throws InputError if the layer sizes do not chain.
  explicit Mlp(std::vector<Layer> layers);
  /// Output for input @p x, computed in single precision (as trained; ~3x faster than double
  /// for the prior's 274k parameters, which stream from memory on every call).
  VecX forward(const VecX& x) const;
  /// Output for input @p x and d output / d input (out x in) into @p jacobian.
  VecX forward(const VecX& x, MatX* jacobian) const;
  /// Sizes "6-256-512-256-36".
  std::string architecture() const;
  /// Number of trainable parameters.
  long parameterCount() const;
  /// The layers.
  const std::vector<Layer>& layers() const { return layers_; }
  /// Input and output sizes.
  int inputSize() const {
    return layers_.empty() ? 0 : static_cast<int>(layers_.front().weight.cols());
  }
  int outputSize() const {
    return layers_.empty() ? 0 : static_cast<int>(layers_.back().weight.rows());
  }

 private:
  std::vector<Layer> layers_;
  std::vector<Eigen::MatrixXf> weight_f_;
  std::vector<Eigen::VectorXf> bias_f_;
};

/// Parses "6-256-512-256-36" into sizes; throws InputError on a malformed string.
std::vector<int> parseArchitecture(const std::string& text);

}  // namespace talon::learn
