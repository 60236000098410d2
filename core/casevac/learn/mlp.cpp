// The network's forward and backward passes, and its file format.
//
// File format "casevac-mlp", version 1 (JSON, written by save_mlp, read by load_mlp):
//
//   {"format": "casevac-mlp", "version": 1,
//    "widths": [25, 25, 25, 4],            input width, then each dense layer's width
//    "hidden_activation": "leaky_relu", "leaky_alpha": 0.24, "output_activation": "linear",
//    "layers": [{"weights": [[...], ...],  one row per output unit, one column per input
//                "biases": [...]},          one per output unit
//               ...]}
//
// Numbers are float32 values written with the shortest decimal text that reads back to the same
// float, so a saved network loads bit for bit. Layer l computes z = weights * x + biases, and every
// layer but the last applies LeakyReLU: max(z, leaky_alpha * z).
#include "casevac/learn/mlp.h"

#include <cmath>
#include <cstdint>
#include <map>

#include <nlohmann/json.hpp>

namespace casevac {
namespace {

using FloatJson = nlohmann::basic_json<std::map, std::vector, std::string, bool, std::int64_t,
                                       std::uint64_t, float>;

constexpr std::string_view kFormat = "casevac-mlp";
constexpr int kVersion = 1;

Error format_error(const std::string& field, const std::string& problem) {
  return invalid_input("mlp: " + field + ": " + problem);
}

const FloatJson* find_member(const FloatJson& object, std::string_view key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

Result<std::vector<int>> read_widths(const FloatJson& root) {
  const FloatJson* widths = find_member(root, "widths");
  if (!widths || !widths->is_array() || widths->size() < 2) {
    return format_error("widths", "must be an array of at least two layer widths");
  }
  std::vector<int> result;
  for (const FloatJson& width : *widths) {
    if (!width.is_number_integer() || width.get<int64_t>() < 1 || width.get<int64_t>() > 1 << 16) {
      return format_error("widths", "every width must be an integer in 1..65536");
    }
    result.push_back(static_cast<int>(width.get<int64_t>()));
  }
  return result;
}

// Appends the numbers of a JSON array of `count` numbers to `out`.
Result<Ok> read_numbers(const FloatJson* array, size_t count, const std::string& field,
                        std::vector<float>& out) {
  if (!array || !array->is_array() || array->size() != count) {
    return format_error(field, "must be an array of " + std::to_string(count) + " numbers");
  }
  for (const FloatJson& number : *array) {
    if (!number.is_number()) return format_error(field, "must hold numbers only");
    out.push_back(number.get<float>());
  }
  return Ok{};
}

}  // namespace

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

template class BasicMlp<float>;
template class BasicMlp<double>;

std::string save_mlp(const Mlp& mlp) {
  FloatJson root = FloatJson::object();
  root["format"] = kFormat;
  root["version"] = kVersion;
  root["widths"] = mlp.widths();
  root["hidden_activation"] = "leaky_relu";
  root["leaky_alpha"] = mlp.leaky_alpha();
  root["output_activation"] = "linear";
  FloatJson layers = FloatJson::array();
  for (int l = 0; l < mlp.layer_count(); ++l) {
    const auto weights = mlp.weights(l);
    FloatJson rows = FloatJson::array();
    for (Eigen::Index o = 0; o < weights.rows(); ++o) {
      FloatJson row = FloatJson::array();
      for (Eigen::Index i = 0; i < weights.cols(); ++i) row.push_back(weights(o, i));
      rows.push_back(std::move(row));
    }
    const auto biases = mlp.biases(l);
    layers.push_back({{"weights", std::move(rows)},
                      {"biases", std::vector<float>(biases.begin(), biases.end())}});
  }
  root["layers"] = std::move(layers);
  return root.dump();
}

Result<Mlp> load_mlp(std::string_view json) {
  const FloatJson root = FloatJson::parse(json.begin(), json.end(), nullptr, false);
  if (root.is_discarded() || !root.is_object()) return invalid_input("mlp: not a JSON object");
  const FloatJson* format = find_member(root, "format");
  const FloatJson* version = find_member(root, "version");
  if (!format || *format != kFormat) return format_error("format", "must be \"casevac-mlp\"");
  if (!version || *version != kVersion) return format_error("version", "must be 1");
  CASEVAC_TRY(std::vector<int> widths, read_widths(root));
  const FloatJson* hidden = find_member(root, "hidden_activation");
  const FloatJson* output = find_member(root, "output_activation");
  const FloatJson* alpha = find_member(root, "leaky_alpha");
  if (!hidden || *hidden != "leaky_relu") {
    return format_error("hidden_activation", "must be \"leaky_relu\"");
  }
  if (!output || *output != "linear")
    return format_error("output_activation", "must be \"linear\"");
  if (!alpha || !alpha->is_number()) return format_error("leaky_alpha", "must be a number");
  const FloatJson* layers = find_member(root, "layers");
  if (!layers || !layers->is_array() || layers->size() != widths.size() - 1) {
    return format_error("layers", "must be an array of one object per layer");
  }
  std::vector<float> flat;
  for (size_t l = 0; l < layers->size(); ++l) {
    const FloatJson& layer = (*layers)[l];
    const std::string field = "layers[" + std::to_string(l) + "]";
    if (!layer.is_object()) return format_error(field, "must be an object");
    const FloatJson* rows = find_member(layer, "weights");
    const auto outputs = static_cast<size_t>(widths[l + 1]);
    if (!rows || !rows->is_array() || rows->size() != outputs) {
      return format_error(field + ".weights", "must hold " + std::to_string(outputs) + " rows");
    }
    std::vector<float> row_major;
    for (const FloatJson& row : *rows) {
      CASEVAC_CHECK_OK(
          read_numbers(&row, static_cast<size_t>(widths[l]), field + ".weights[]", row_major));
    }
    for (size_t i = 0; i < static_cast<size_t>(widths[l]); ++i) {  // to column-major
      for (size_t o = 0; o < outputs; ++o) flat.push_back(row_major[o * widths[l] + i]);
    }
    CASEVAC_CHECK_OK(read_numbers(find_member(layer, "biases"), outputs, field + ".biases", flat));
  }
  return Mlp::from_parameters(
      std::move(widths), alpha->get<float>(),
      Eigen::Map<const Eigen::VectorXf>(flat.data(), static_cast<Eigen::Index>(flat.size())));
}

}  // namespace casevac
