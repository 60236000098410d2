#include "replicate/report/render.h"

#include <algorithm>
#include <cstdio>
#include <initializer_list>
#include <string_view>

namespace casevac::cli {
namespace {

std::string pad_right(const std::string& text, std::size_t width) {
  return text.size() >= width ? text : text + std::string(width - text.size(), ' ');
}

std::string pad_left(const std::string& text, std::size_t width) {
  return text.size() >= width ? text : std::string(width - text.size(), ' ') + text;
}

nlohmann::json values_json(const std::vector<std::optional<double>>& values) {
  nlohmann::json array = nlohmann::json::array();
  for (const auto& v : values) array.push_back(v ? nlohmann::json(*v) : nlohmann::json(nullptr));
  return array;
}

// A line's 95% intervals, per column [low, high] or null, and their kind ("wilson" for counts,
// "bootstrap" for means).
nlohmann::json intervals_json(const Line& line) {
  nlohmann::json per_column = nlohmann::json::array();
  for (const auto& interval : line.intervals) {
    per_column.push_back(interval ? nlohmann::json::array({interval->low, interval->high})
                                  : nlohmann::json(nullptr));
  }
  return {{"kind", line.interval_kind}, {"per_column", per_column}};
}

}  // namespace

std::string table_heading(const TableSummary& summary) {
  if (summary.number == kCompareTable) {
    return "Comparison. " + summary.title + " (profiles " + summary.profile + ")";
  }
  return "Table " + std::to_string(summary.number) + ". " + summary.title + " (profile " +
         summary.profile + ")";
}

bool has_published(const Block& block) {
  return std::any_of(block.lines.begin(), block.lines.end(),
                     [](const Line& line) { return !line.paper.empty(); });
}

std::string format_published(const std::optional<double>& value) {
  std::string text = format_value(value, 2);
  if (text.find('.') == std::string::npos) return text;
  while (text.back() == '0') text.pop_back();
  if (text.back() == '.') text.pop_back();
  return text;
}

std::string format_value(const std::optional<double>& value, int decimals) {
  if (!value) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, *value);
  std::string text = buffer;
  // A tiny negative rounds to "-0.00": a regret of 660.9999999999995 against 661 is 0.
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string render_text(const TableSummary& summary) {
  std::string out;
  // Appended piece by piece: GCC 12 warns falsely on "literal" + std::string.
  auto add = [&out](std::initializer_list<std::string_view> pieces) {
    for (std::string_view piece : pieces) out += piece;
  };
  // Scenario names and other user text, with their control characters escaped: a name cannot
  // move the cursor or break a table's lines.
  if (summary.number == kCompareTable) {
    add({one_line(table_heading(summary)), "\n"});
  } else {
    add({"Table ", std::to_string(summary.number), ". ", summary.title,
         "  [profile: ", summary.profile, "]\n"});
  }
  for (const std::string& line : summary.setup) add({"  ", one_line(line), "\n"});
  for (const Block& block : summary.blocks) {
    std::size_t label_width = 0;
    for (const Line& line : block.lines) label_width = std::max(label_width, line.label.size());
    constexpr std::size_t kCell = 11;
    add({"\n"});
    if (!block.heading.empty()) add({one_line(block.heading), "\n"});
    if (!has_published(block)) {  // ours only, a column as wide as its label
      add({pad_right("", label_width)});
      for (const std::string& column : block.columns)
        add({"  ", pad_left(one_line(column), kCell)});
      add({"\n"});
      for (const Line& line : block.lines) {
        add({pad_right(line.label, label_width)});
        for (std::size_t c = 0; c < line.ours.size(); ++c) {
          const std::size_t width = std::max(kCell, block.columns[c].size());
          add({"  ", pad_left(format_value(line.ours[c], line.decimals), width)});
        }
        add({"\n"});
      }
      continue;
    }
    add({pad_right("", label_width)});
    for (const std::string& column : block.columns) {
      add({"  ", pad_left(one_line(column), 2 * kCell + 1)});
    }
    add({"\n", pad_right("", label_width)});
    for (std::size_t c = 0; c < block.columns.size(); ++c) {
      add({"  ", pad_left("ours", kCell), " ", pad_left("paper", kCell)});
    }
    add({"\n"});
    for (const Line& line : block.lines) {
      add({pad_right(line.label, label_width)});
      for (std::size_t c = 0; c < line.ours.size(); ++c) {
        const std::string paper = line.paper.empty() ? "" : format_published(line.paper[c]);
        add({"  ", pad_left(format_value(line.ours[c], line.decimals), kCell), " ",
             pad_left(paper, kCell)});
      }
      add({"\n"});
    }
  }
  if (summary.differences.empty()) return out;
  add({"\nWhere and why ours differ:\n"});
  for (const std::string& line : summary.differences) add({"  - ", one_line(line), "\n"});
  return out;
}

nlohmann::json to_json(const TableSummary& summary) {
  nlohmann::json blocks = nlohmann::json::array();
  for (const Block& block : summary.blocks) {
    nlohmann::json lines = nlohmann::json::array();
    for (const Line& line : block.lines) {
      nlohmann::json entry = {
          {"label", line.label},
          {"ours", values_json(line.ours)},
          {"paper", line.paper.empty() ? nlohmann::json(nullptr) : values_json(line.paper)},
          {"decimals", line.decimals}};
      if (!line.intervals.empty()) entry["intervals"] = intervals_json(line);
      lines.push_back(std::move(entry));
    }
    blocks.push_back({{"heading", block.heading}, {"columns", block.columns}, {"lines", lines}});
  }
  return {{"table", summary.number},    {"title", summary.title},
          {"profile", summary.profile}, {"setup", summary.setup},
          {"blocks", blocks},           {"differences", summary.differences}};
}

}  // namespace casevac::cli
