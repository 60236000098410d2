#include "replicate/engine/table.h"

#include "io/files.h"

namespace casevac::cli {

Result<Published> Published::load(const std::string& path) {
  CASEVAC_TRY(const std::string text, read_file(path));
  Published published;
  published.root_ = nlohmann::json::parse(text, nullptr, false);
  if (published.root_.is_discarded() || !published.root_.contains("tables")) {
    return invalid_input(path + ": not a published-results file (malformed JSON or no \"tables\")");
  }
  return published;
}

const nlohmann::json& Published::table(int table) const {
  static const nlohmann::json kEmpty = nlohmann::json::object();
  const auto& tables = root_["tables"];
  const auto it = tables.find(std::to_string(table));
  return it == tables.end() ? kEmpty : *it;
}

std::optional<double> Published::value(int table, const std::string& block, const std::string& row,
                                       int column) const {
  const nlohmann::json& t = this->table(table);
  const nlohmann::json* rows = nullptr;
  if (block.empty()) {
    if (t.contains("rows")) rows = &t["rows"];
  } else if (t.contains("blocks") && t["blocks"].contains(block)) {
    rows = &t["blocks"][block];
  }
  if (rows == nullptr || !rows->contains(row)) return std::nullopt;
  const nlohmann::json& values = (*rows)[row];
  if (!values.is_array() || column < 0 || column >= static_cast<int>(values.size()) ||
      !values[column].is_number()) {
    return std::nullopt;
  }
  return values[column].get<double>();
}

}  // namespace casevac::cli
