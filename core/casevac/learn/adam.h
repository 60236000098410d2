// The Adam optimizer as Keras 2.4 / TensorFlow 2.5 implement it (the authors' 'adam').
//
// Per parameter, at step t = 1, 2, ...:
//   m <- m + (1 - beta1) (g - m)          v <- v + (1 - beta2) (g^2 - v)
//   lr_t = learning_rate * sqrt(1 - beta2^t) / (1 - beta1^t)
//   p <- p - lr_t * m / (sqrt(v) + epsilon)
// Keras's epsilon is the "epsilon hat" of Kingma and Ba (added to the uncorrected sqrt(v)), not
// the epsilon of their Algorithm 1. The optimizer knows nothing of the network: it updates a flat
// parameter vector along a gradient of the same size.
#pragma once

#include <cstdint>

#include <Eigen/Core>

namespace casevac {

/// Keras's defaults.
struct AdamConfig {
  double learning_rate = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-7;
};

template <class Scalar>
class BasicAdam {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;

  BasicAdam() = default;
  /// Zero moments for `parameter_count` parameters.
  explicit BasicAdam(Eigen::Index parameter_count, const AdamConfig& config = {});

  /// One step: moves `parameters` against `gradient` (both of parameter_count entries).
  void update(Eigen::Ref<Vector> parameters, const Eigen::Ref<const Vector>& gradient);

  /// Sets the learning rate of the updates from now on (a schedule's; the moments stay).
  void set_learning_rate(double learning_rate) { config_.learning_rate = learning_rate; }

  /// The number of updates so far (t).
  int64_t steps() const { return steps_; }
  const AdamConfig& config() const { return config_; }

 private:
  AdamConfig config_;
  Vector m_;
  Vector v_;
  int64_t steps_ = 0;
};

using Adam = BasicAdam<float>;

extern template class BasicAdam<float>;
extern template class BasicAdam<double>;

}  // namespace casevac
