// The definitions of BasicMlp's members: its forward and backward passes. Included only by
// mlp_float.cpp and mlp_double.cpp, which instantiate it once per scalar type, so that the two
// instantiations (the Eigen-heaviest code of the core) compile in parallel.
#pragma once

#include <cmath>

#include "casevac/learn/mlp.h"

namespace casevac {

template <class Scalar>
BasicMlp<Scalar>::BasicMlp(std::vector<int> widths, Scalar leaky_alpha)
    : widths_(std::move(widths)), alpha_(leaky_alpha) {
  CASEVAC_ASSERT(widths_.size() >= 2);
  Eigen::Index size = 0;
  for (int l = 0; l < layer_count(); ++l) {
    offsets_.push_back(size);
    size += Eigen::Index{widths_[l + 1]} * (widths_[l] + 1);
  }
  parameters_ = Vector::Zero(size);
}

template <class Scalar>
BasicMlp<Scalar>::BasicMlp(std::vector<int> widths, Scalar leaky_alpha, Rng& init_rng)
    : BasicMlp(std::move(widths), leaky_alpha) {
  CASEVAC_ASSERT(leaky_alpha >= 0 && leaky_alpha < 1);
  for (int l = 0; l < layer_count(); ++l) {
    CASEVAC_ASSERT(widths_[l] >= 1 && widths_[l + 1] >= 1);
    const double limit = std::sqrt(6.0 / (widths_[l] + widths_[l + 1]));  // Glorot uniform
    for (Scalar& w : weights(l, parameters_).reshaped()) {
      w = static_cast<Scalar>((2 * init_rng.uniform01() - 1) * limit);
    }
  }
}

template <class Scalar>
Result<BasicMlp<Scalar>> BasicMlp<Scalar>::from_parameters(std::vector<int> widths,
                                                           Scalar leaky_alpha, Vector parameters) {
  if (widths.size() < 2) return invalid_input("mlp: at least two layer widths are needed");
  for (int width : widths) {
    if (width < 1) return invalid_input("mlp: every layer width must be at least 1");
  }
  if (!(leaky_alpha >= 0 && leaky_alpha < 1)) {
    return invalid_input("mlp: leaky_alpha must be in [0, 1)");
  }
  BasicMlp mlp(std::move(widths), leaky_alpha);
  if (parameters.size() != mlp.parameters_.size()) {
    return invalid_input("mlp: " + std::to_string(mlp.parameters_.size()) +
                         " parameters expected, got " + std::to_string(parameters.size()));
  }
  mlp.parameters_ = std::move(parameters);
  return mlp;
}

template <class Scalar>
Eigen::Map<const typename BasicMlp<Scalar>::Matrix> BasicMlp<Scalar>::weights(int layer) const {
  return {parameters_.data() + offsets_[layer], widths_[layer + 1], widths_[layer]};
}

template <class Scalar>
Eigen::Map<typename BasicMlp<Scalar>::Matrix> BasicMlp<Scalar>::weights(
    int layer, Eigen::Ref<Vector> flat) const {
  return {flat.data() + offsets_[layer], widths_[layer + 1], widths_[layer]};
}

template <class Scalar>
Eigen::Map<const typename BasicMlp<Scalar>::Vector> BasicMlp<Scalar>::biases(int layer) const {
  const Eigen::Index rows = widths_[layer + 1];
  return {parameters_.data() + offsets_[layer] + rows * widths_[layer], rows};
}

template <class Scalar>
void BasicMlp<Scalar>::reserve(Workspace& work, Eigen::Index batch) const {
  work.activations_.resize(layer_count());
  int widest = 1;
  for (int l = 0; l < layer_count(); ++l) {
    Matrix& a = work.activations_[l];
    if (a.rows() != widths_[l + 1] || a.cols() < batch) {
      a.resize(widths_[l + 1], std::max(batch, a.cols()));
    }
    widest = std::max(widest, widths_[l + 1]);
  }
  for (Matrix& delta : work.delta_) {
    if (delta.rows() < widest || delta.cols() < batch) {
      delta.resize(std::max<Eigen::Index>(widest, delta.rows()), std::max(batch, delta.cols()));
    }
  }
}

template <class Scalar>
Eigen::Ref<const typename BasicMlp<Scalar>::Matrix> BasicMlp<Scalar>::forward(
    const Eigen::Ref<const Matrix>& inputs, Workspace& work) const {
  CASEVAC_ASSERT(inputs.rows() == input_size());
  const Eigen::Index batch = inputs.cols();
  reserve(work, batch);
  for (int l = 0; l < layer_count(); ++l) {
    auto out = work.activations_[l].leftCols(batch);
    out.colwise() = biases(l);  // then accumulate the product: no separate zeroing pass
    if (l == 0) {
      out.noalias() += weights(0) * inputs;
    } else {
      out.noalias() += weights(l) * work.activations_[l - 1].leftCols(batch);
    }
    if (l + 1 < layer_count()) out = out.cwiseMax(alpha_ * out);  // LeakyReLU, 0 <= alpha < 1
  }
  return work.activations_.back().leftCols(batch);
}

template <class Scalar>
Scalar BasicMlp<Scalar>::loss_gradient(const Eigen::Ref<const Matrix>& inputs,
                                       const Eigen::Ref<const Matrix>& targets, Workspace& work,
                                       Eigen::Ref<Vector> gradient, Loss loss) const {
  CASEVAC_ASSERT(targets.rows() == output_size() && targets.cols() == inputs.cols());
  CASEVAC_ASSERT(gradient.size() == parameters_.size());
  const Eigen::Index batch = inputs.cols();
  const Eigen::Ref<const Matrix> outputs = forward(inputs, work);
  const int last = layer_count() - 1;
  auto delta = work.delta_[last % 2].topLeftCorner(output_size(), batch);
  delta = outputs - targets;
  const Scalar count = static_cast<Scalar>(batch * output_size());
  Scalar mean_loss = 0;
  if (loss == Loss::kMeanSquared) {
    mean_loss = delta.squaredNorm() / count;
    delta *= Scalar(2) / count;  // d(mean of squares) / d(outputs)
  } else {
    const auto e = delta.array().abs();
    mean_loss = (e <= Scalar(1)).select(Scalar(0.5) * e.square(), e - Scalar(0.5)).sum() / count;
    delta = delta.array().max(Scalar(-1)).min(Scalar(1)).matrix() / count;  // the error, clipped
  }
  for (int l = last; l >= 0; --l) {
    const Eigen::Index rows = widths_[l + 1];
    auto error = work.delta_[l % 2].topLeftCorner(rows, batch);  // dLoss/dz of layer l
    if (l == 0) {
      weights(0, gradient).noalias() = error * inputs.transpose();
    } else {
      weights(l, gradient).noalias() = error * work.activations_[l - 1].leftCols(batch).transpose();
    }
    auto bias_gradient = gradient.segment(offsets_[l] + rows * widths_[l], rows);
    bias_gradient = error.col(0);  // the sum over samples, a column at a time (vectorized)
    for (Eigen::Index c = 1; c < batch; ++c) bias_gradient += error.col(c);
    if (l == 0) break;
    auto below = work.delta_[(l - 1) % 2].topLeftCorner(widths_[l], batch);
    below.noalias() = weights(l).transpose() * error;
    const auto activation = work.activations_[l - 1].leftCols(batch).array();
    below = (activation > Scalar(0)).select(below.array(), alpha_ * below.array()).matrix();
  }
  return mean_loss;
}

template <class Scalar>
double BasicMlp<Scalar>::forward_flops() const {
  double flops = 0;
  for (int l = 0; l < layer_count(); ++l) flops += 2.0 * widths_[l] * widths_[l + 1];
  return flops;
}

template <class Scalar>
double BasicMlp<Scalar>::gradient_flops() const {
  double flops = 2 * forward_flops();  // the forward pass and the weight gradients
  for (int l = 1; l < layer_count(); ++l) flops += 2.0 * widths_[l] * widths_[l + 1];
  return flops;
}

}  // namespace casevac
