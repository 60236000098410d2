// Printing table summaries: as text beside the published figures, and as JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "experiment.h"

namespace casevac::cli {

/// The table as aligned text: each column shows ours and the paper's figure.
std::string render_text(const TableSummary& summary);

/// The table as JSON: {table, title, profile, setup, blocks: [{heading, columns, lines: [...]}],
/// differences}.
nlohmann::json to_json(const TableSummary& summary);

/// A published figure as the paper prints it: up to two decimals, no trailing zeros; "-" absent.
std::string format_published(const std::optional<double>& value);

/// A value with `decimals` digits, "-" when absent.
std::string format_value(const std::optional<double>& value, int decimals);

}  // namespace casevac::cli
