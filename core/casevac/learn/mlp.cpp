// The network's file format (its forward and backward passes: mlp_passes.h).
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

#include "casevac/game/input_limits.h"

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
  if (auto limits = check_json_limits(json, kMaxNetworkBytes); !limits) {
    return Error{limits.error().code, "mlp: " + limits.error().message};
  }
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
