// Printing table summaries: as text beside the published figures, and as JSON.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "replicate/engine/table.h"

namespace casevac::cli {

/// The table as aligned text: each column shows ours and the paper's figure.
std::string render_text(const TableSummary& summary);

/// The table as JSON: {table, title, profile, setup, blocks: [{heading, columns, lines: [...]}],
/// differences}.
nlohmann::json to_json(const TableSummary& summary);

/// "Table N. Title (profile P)", or for the comparison "Comparison. Title (profiles P, Q)".
std::string table_heading(const TableSummary& summary);

/// Whether any row of `block` has a published figure (else it shows ours only: the comparison).
bool has_published(const Block& block);

/// A published figure as the paper prints it: up to two decimals, no trailing zeros; "-" absent.
std::string format_published(const std::optional<double>& value);

/// A value with `decimals` digits, "-" when absent.
std::string format_value(const std::optional<double>& value, int decimals);

}  // namespace casevac::cli
