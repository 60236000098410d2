#include "casevac/methods/json_forms.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace casevac {

using nlohmann::json;

json finite_or_null(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json optional_json(const std::optional<int>& value) {
  return value ? json(*value) : json(nullptr);
}

json optional_json(const std::optional<double>& value) {
  return value ? finite_or_null(*value) : json(nullptr);
}

json float_json(float value) {
  // The fewest significant digits that read back as the same float (9 always do); libc++ of
  // Emscripten 3.1.6 has no to_chars for floating point.
  char text[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(value));
    if (std::strtof(text, nullptr) == value) break;
  }
  return std::strtod(text, nullptr);
}

std::string_view early_exit_name(EarlyExit rule) {
  switch (rule) {
    case EarlyExit::kContinue:
      return "continue";
    case EarlyExit::kEndAsLoss:
      return "end_as_loss";
    case EarlyExit::kEndAsSuccess:
      return "end_as_success";
  }
  return "continue";
}

json to_json(const Rules& rules) {
  return {{"early_exit", early_exit_name(rules.early_exit)},
          {"early_exit_pays_exit", rules.early_exit_pays_exit},
          {"step_cap", optional_json(rules.step_cap)},
          {"lose_below_score", optional_json(rules.lose_below_score)},
          {"shared_random_coin", rules.shared_random_coin}};
}

json to_json(const PolicyEvaluation& e) {
  return {{"expected_return", finite_or_null(e.expected_return)},
          {"success_probability", e.success_probability},
          {"reward_probability", e.reward_probability},
          {"termination_probability", e.termination_probability},
          {"always_terminates", e.always_terminates}};
}

std::string dump(const json& value, int indent) {
  return value.dump(indent, ' ', false, json::error_handler_t::replace);
}

}  // namespace casevac
