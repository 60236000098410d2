// JSON forms of the core's values that several adaptors print (the session room's own; the
// public API passes JSON as text). Doubles are round-trip; a non-finite double (an expected
// return of a policy that may run forever) is written as null.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "casevac/game/exact.h"
#include "casevac/game/game.h"

namespace casevac {

/// A finite double, or null.
nlohmann::json finite_or_null(double x);
/// An optional number, or null.
nlohmann::json optional_json(const std::optional<int>& value);
nlohmann::json optional_json(const std::optional<double>& value);
/// A float32 setting as the shortest decimal that reads back as the same float (0.24, not the
/// widened double 0.23999999463558197).
nlohmann::json float_json(float value);
/// "continue", "end_as_loss" or "end_as_success".
std::string_view early_exit_name(EarlyExit rule);

nlohmann::json to_json(const Rules& rules);
nlohmann::json to_json(const PolicyEvaluation& evaluation);

/// JSON text (compact, or indented by `indent` spaces); invalid UTF-8 in a string is replaced,
/// never an abort.
std::string dump(const nlohmann::json& value, int indent = -1);

}  // namespace casevac
