// A small dense network (multi-layer perceptron) for Q-values, as the authors' Keras model:
//
//   input (n^2) -> Dense(n^2) -> LeakyReLU(0.24) -> Dense(n^2) -> LeakyReLU(0.24) -> Dense(4)
//
// with a linear output, Glorot-uniform weights and zero biases (Keras defaults), trained on the
// mean squared error (Keras 'mse': the mean over outputs and samples) or the Huber loss (Keras
// 'huber', delta 1: squared within 1 of the target, linear beyond, so that one large error does
// not dominate a batch; also a mean over outputs and samples). It knows nothing of the game.
// Batches are matrices whose columns are samples. All parameters live in one flat vector (layer by
// layer: the weights, an outputs x inputs column-major matrix, then the biases), so an optimizer
// updates them in one pass and a gradient has the same layout.
//
// float is the default scalar (Keras float32); the double instantiation serves the gradient check.
// Once a workspace has seen the largest batch, forward and gradient passes allocate nothing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "casevac/game/result.h"
#include "casevac/game/rng.h"

namespace casevac {

template <class Scalar>
class BasicMlp;

/// The loss a batch is fitted on, per output: e = output - target.
enum class Loss : uint8_t {
  kMeanSquared,  ///< e^2 (Keras 'mse')
  kHuber,        ///< e^2 / 2 when |e| <= 1, else |e| - 1/2 (Keras 'huber', delta 1)
};

/// Activations and back-propagated errors of one batch, reused between calls.
template <class Scalar>
class MlpWorkspace {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;

 private:
  friend class BasicMlp<Scalar>;
  std::vector<Matrix> activations_;  ///< the output of layer l is activations_[l]
  Matrix delta_[2];                  ///< dLoss/dz of the layer being back-propagated, alternating
};

template <class Scalar>
class BasicMlp {
 public:
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Workspace = MlpWorkspace<Scalar>;

  /// An empty network (no layers); assign a real one before use.
  BasicMlp() = default;

  /// Layers widths[0] -> widths[1] -> ... -> widths.back() (at least two widths, each >= 1):
  /// Glorot-uniform weights drawn from `init_rng`, zero biases. 0 <= leaky_alpha < 1.
  BasicMlp(std::vector<int> widths, Scalar leaky_alpha, Rng& init_rng);

  /// A network with the given parameters (the flat layout above); fails on a size mismatch.
  static Result<BasicMlp> from_parameters(std::vector<int> widths, Scalar leaky_alpha,
                                          Vector parameters);

  /// The layer widths, input first.
  const std::vector<int>& widths() const { return widths_; }
  int input_size() const { return widths_.front(); }
  int output_size() const { return widths_.back(); }
  /// The number of dense layers (widths().size() - 1).
  int layer_count() const { return static_cast<int>(widths_.size()) - 1; }
  Scalar leaky_alpha() const { return alpha_; }

  /// Every weight and bias, in the flat layout.
  const Vector& parameters() const { return parameters_; }
  Vector& parameters() { return parameters_; }

  /// Layer l's weights, outputs x inputs (a view into parameters()).
  Eigen::Map<const Matrix> weights(int layer) const;
  /// Layer l's biases (a view into parameters()).
  Eigen::Map<const Vector> biases(int layer) const;
  /// Where layer l's weights start in the flat layout (its biases follow them).
  Eigen::Index weights_offset(int layer) const { return offsets_[layer]; }

  /// The network's outputs (output_size x batch) for `inputs` (input_size x batch); the view
  /// stays valid until the workspace is used again.
  Eigen::Ref<const Matrix> forward(const Eigen::Ref<const Matrix>& inputs, Workspace& work) const;

  /// The loss of a batch against `targets` (output_size x batch), the mean over outputs and
  /// samples; writes its gradient with respect to parameters() into `gradient` (same size as
  /// parameters()).
  Scalar loss_gradient(const Eigen::Ref<const Matrix>& inputs,
                       const Eigen::Ref<const Matrix>& targets, Workspace& work,
                       Eigen::Ref<Vector> gradient, Loss loss = Loss::kMeanSquared) const;

  /// Multiply-add FLOPs (2 per multiply-add) of forward() for one sample.
  double forward_flops() const;
  /// FLOPs of loss_gradient() for one sample (forward, then weight and error back-propagation).
  double gradient_flops() const;

 private:
  BasicMlp(std::vector<int> widths, Scalar leaky_alpha);  // the layout, every parameter 0
  void reserve(Workspace& work, Eigen::Index batch) const;
  Eigen::Map<Matrix> weights(int layer, Eigen::Ref<Vector> flat) const;

  std::vector<int> widths_;
  std::vector<Eigen::Index> offsets_;  ///< start of each layer's weights in parameters_
  Scalar alpha_ = 0;
  Vector parameters_;
};

using Mlp = BasicMlp<float>;

extern template class BasicMlp<float>;
extern template class BasicMlp<double>;

/// The network as JSON text (format "casevac-mlp" version 1, documented in mlp.cpp).
std::string save_mlp(const Mlp& mlp);

/// A network from save_mlp's text; every field is checked.
Result<Mlp> load_mlp(std::string_view json);

}  // namespace casevac
