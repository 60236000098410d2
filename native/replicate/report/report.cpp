#include "replicate/report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/files.h"
#include "io/scenario_files.h"
#include "replicate/engine/manifest.h"
#include "replicate/report/render.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

std::string escape_html(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string number(double x, int decimals) {
  return format_value(x, decimals);
}

// "ours" cell text: the value and, when known, its 95% interval.
std::string ours_text(const Line& line, std::size_t c) {
  std::string text = format_value(line.ours[c], line.decimals);
  if (c < line.intervals.size() && line.intervals[c] && line.ours[c]) {
    const int d = line.interval_kind == "wilson" ? 1 : line.decimals;
    text +=
        " [" + number(line.intervals[c]->low, d) + ", " + number(line.intervals[c]->high, d) + "]";
  }
  return text;
}

std::string paper_text(const Line& line, std::size_t c) {
  return line.paper.empty() ? "" : format_published(line.paper[c]);
}

// The manifest's settings, the comparison's scenarios by name (their contents are in the file).
std::string settings_text(const json& manifest) {
  json settings = manifest.value("settings", json());
  if (settings.contains("compare") && settings["compare"].contains("scenarios")) {
    json names = json::array();
    for (const json& s : settings["compare"]["scenarios"]) {
      const bool named = s.is_object() && s.contains("name") && s["name"].is_string();
      names.push_back(named ? s["name"] : json("?"));
    }
    settings["compare"]["scenarios"] = names;
  }
  return settings.dump();
}

std::vector<std::string> manifest_lines(const json& manifest) {
  auto field = [&](const char* key) {
    const json& v = manifest.value(key, json());
    return v.is_string() ? v.get<std::string>() : v.dump();
  };
  std::vector<std::string> lines{
      "casevac " + field("casevac_version") + " (git " + field("git_revision") + ", " +
          field("compiler") + ", " + field("build_type") +
          (manifest.contains("simd") ? ", SIMD " + field("simd") : "") + ")",
      "root seed " + field("seed") + "; profiles " + field("profiles") + "; tables " +
          field("tables") + "; settings " + settings_text(manifest)};
  if (manifest.contains("merged_from")) {
    lines.push_back("merged from " + std::to_string(manifest["merged_from"].size()) + " shards");
  }
  if (manifest.contains("machine")) lines.push_back("machine " + manifest["machine"].dump());
  if (manifest.contains("command_line")) lines.push_back("command: " + field("command_line"));
  return lines;
}

const char* const kIntervalNote =
    "Brackets: 95% intervals (Wilson score for counts, percentile bootstrap of 2000 resamples for "
    "means).";

}  // namespace

Result<std::vector<TableSummary>> summarize_plan(const ReplicationPlan& plan,
                                                 const std::vector<UnitRecord>& records) {
  CASEVAC_TRY(const Published published, Published::load(assets_dir() + "/paper-results.json"));
  const auto grouped = records_by_column(plan, records);
  std::vector<TableSummary> summaries;
  for (std::size_t t = 0; t < plan.tables.size(); ++t) {
    const PlannedTable& table = plan.tables[t];
    TableSummary summary =
        table.definition->summarize(table.settings, table.columns, grouped[t], published);
    std::size_t planned = 0;
    std::size_t found = 0;
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      planned += static_cast<std::size_t>(table.columns[c].units);
      found += grouped[t][c].size();
    }
    if (found < planned) {
      summary.setup.push_back("partial: " + std::to_string(found) + " of " +
                              std::to_string(planned) + " units present");
    }
    summaries.push_back(std::move(summary));
  }
  return summaries;
}

std::string report_markdown(const std::vector<TableSummary>& summaries, const json& manifest) {
  std::string md = "# casevac replication report\n\n";
  for (const std::string& line : manifest_lines(manifest)) md += "- " + line + "\n";
  md += "\n" + std::string(kIntervalNote) + " Charts are in report.html.\n";
  for (const TableSummary& s : summaries) {
    // User text (scenario names) on one line each, so that it cannot break the document.
    md += "\n## " + one_line(table_heading(s)) + "\n\n";
    for (const std::string& line : s.setup) md += "- " + one_line(line) + "\n";
    for (const Block& block : s.blocks) {
      md += "\n";
      if (!block.heading.empty()) md += "**" + one_line(block.heading) + "**\n\n";
      const bool paper = has_published(block);
      md += "| |";
      for (const std::string& column : block.columns) {
        md.append(" ").append(one_line(column)).append(paper ? " (ours) | paper |" : " |");
      }
      md += "\n|---|";
      for (std::size_t c = 0; c < block.columns.size(); ++c) md += paper ? "---:|---:|" : "---:|";
      md += "\n";
      for (const Line& line : block.lines) {
        md += "| " + line.label + " |";
        for (std::size_t c = 0; c < line.ours.size(); ++c) {
          md.append(" ").append(ours_text(line, c));
          md += paper ? " | " + paper_text(line, c) + " |" : std::string(" |");
        }
        md += "\n";
      }
    }
    if (s.differences.empty()) continue;
    md += "\nWhere and why ours differ:\n\n";
    for (const std::string& line : s.differences) md += "- " + one_line(line) + "\n";
  }
  return md;
}

std::string chart_svg(const Chart& chart) {
  constexpr double kWidth = 560;
  constexpr double kHeight = 300;
  constexpr double kLeft = 56;
  constexpr double kRight = 16;
  constexpr double kTop = 28;
  constexpr double kBottom = 44;
  const char* const colours[] = {"#1f5fd1", "#c62828", "#2e7d32", "#8e24aa", "#ef6c00", "#00838f"};
  struct Bar {
    double x0, x1, y;
  };
  std::vector<std::vector<Bar>> bars(chart.series.size());
  double x_min = INFINITY, x_max = -INFINITY, y_max = 0, y_min = 0;
  if (chart.kind == "histogram") {
    for (const auto& s : chart.series) {
      for (double v : s.y) {
        x_min = std::min(x_min, v);
        x_max = std::max(x_max, v);
      }
    }
    if (!std::isfinite(x_min)) x_min = 0, x_max = 1;
    if (x_max == x_min) x_min -= 0.5, x_max += 0.5;
    constexpr int kBins = 20;
    const double width = (x_max - x_min) / kBins;
    for (std::size_t i = 0; i < chart.series.size(); ++i) {
      std::vector<int> counts(kBins, 0);
      for (double v : chart.series[i].y) {
        ++counts[std::min(kBins - 1, static_cast<int>((v - x_min) / width))];
      }
      for (int b = 0; b < kBins; ++b) {
        bars[i].push_back({x_min + b * width, x_min + (b + 1) * width, double(counts[b])});
        y_max = std::max(y_max, double(counts[b]));
      }
    }
  } else if (chart.kind == "bars") {
    // Category c spans [c - 0.5, c + 0.5]; its series' bars share 80% of that, side by side.
    const double slot = 0.8 / static_cast<double>(std::max<std::size_t>(1, chart.series.size()));
    x_min = -0.5;
    x_max = static_cast<double>(chart.categories.size()) - 0.5;
    for (std::size_t i = 0; i < chart.series.size(); ++i) {
      for (std::size_t c = 0; c < chart.series[i].y.size(); ++c) {
        const double y = chart.series[i].y[c];
        if (!std::isfinite(y)) continue;
        const double left = static_cast<double>(c) - 0.4 + slot * static_cast<double>(i);
        bars[i].push_back({left, left + slot, y});
        y_max = std::max(y_max, y);
        y_min = std::min(y_min, y);
      }
    }
    if (x_max <= x_min) x_max = x_min + 1;
    y_max += 0.35 * (y_max - y_min);  // room for the legend above the bars
  } else {
    for (const auto& s : chart.series) {
      for (double x : s.x) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
      for (double y : s.y) y_max = std::max(y_max, y), y_min = std::min(y_min, y);
    }
    if (!std::isfinite(x_min)) x_min = 0, x_max = 1;
    if (x_max == x_min) x_min -= 1, x_max += 1;
  }
  if (y_max <= y_min) y_max = y_min + 1;
  auto sx = [&](double x) {
    return kLeft + (x - x_min) / (x_max - x_min) * (kWidth - kLeft - kRight);
  };
  auto sy = [&](double y) {
    return kHeight - kBottom - (y - y_min) / (y_max - y_min) * (kHeight - kTop - kBottom);
  };
  char buf[256];
  std::string svg;
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 %g %g\" width=\"%g\" "
                "height=\"%g\" role=\"img\" aria-label=\"%s\">",
                kWidth, kHeight, kWidth, kHeight, escape_html(chart.title).c_str());
  svg += buf;
  svg += "<style>text{font:11px sans-serif;fill:#333}.t{font-weight:bold;font-size:12px}</style>";
  std::snprintf(buf, sizeof buf, "<text class=\"t\" x=\"%g\" y=\"16\">", kLeft);
  svg += buf + escape_html(chart.title) + "</text>";
  std::snprintf(buf, sizeof buf,
                "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#888\"/>"
                "<line x1=\"%g\" y1=\"%g\" x2=\"%g\" y2=\"%g\" stroke=\"#888\"/>",
                kLeft, kHeight - kBottom, kWidth - kRight, kHeight - kBottom, kLeft, kTop, kLeft,
                kHeight - kBottom);
  svg += buf;
  for (int i = 0; i <= 4; ++i) {
    const double y = y_min + (y_max - y_min) * i / 4;
    const double x = x_min + (x_max - x_min) * i / 4;
    std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" text-anchor=\"end\">%.4g</text>",
                  kLeft - 4, sy(y) + 4, y);
    svg += buf;
    if (chart.kind == "bars") continue;  // bars label their categories instead
    std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">%.4g</text>",
                  sx(x), kHeight - kBottom + 14, x);
    svg += buf;
  }
  if (chart.kind == "bars" && y_min < 0) {  // the zero line, where regrets go below it
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%g\" y1=\"%.1f\" x2=\"%g\" y2=\"%.1f\" stroke=\"#888\"/>", kLeft,
                  sy(0), kWidth - kRight, sy(0));
    svg += buf;
  }
  for (std::size_t c = 0; c < chart.categories.size(); ++c) {
    std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">",
                  sx(static_cast<double>(c)), kHeight - kBottom + 14);
    svg += buf + escape_html(chart.categories[c]) + "</text>";
  }
  std::snprintf(buf, sizeof buf, "<text x=\"%g\" y=\"%g\" text-anchor=\"middle\">",
                (kLeft + kWidth) / 2, kHeight - 8);
  svg += buf + escape_html(chart.x_label) + "</text>";
  std::snprintf(buf, sizeof buf,
                "<text x=\"12\" y=\"%g\" transform=\"rotate(-90 12 %g)\" "
                "text-anchor=\"middle\">",
                (kTop + kHeight - kBottom) / 2, (kTop + kHeight - kBottom) / 2);
  svg += buf + escape_html(chart.y_label) + "</text>";
  for (std::size_t i = 0; i < chart.series.size(); ++i) {
    const char* colour = colours[i % 6];
    if (chart.kind == "histogram" || chart.kind == "bars") {
      const double opacity = chart.kind == "bars" ? 0.85 : 0.45;
      for (const Bar& b : bars[i]) {
        if (chart.kind == "histogram" && b.y <= 0) continue;
        const double top = std::min(sy(b.y), sy(0));
        std::snprintf(buf, sizeof buf,
                      "<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"%s\" "
                      "fill-opacity=\"%g\"/>",
                      sx(b.x0), top, std::max(1.0, sx(b.x1) - sx(b.x0) - 1),
                      std::abs(sy(0) - sy(b.y)), colour, opacity);
        svg += buf;
      }
    } else {
      std::string points;
      const auto& s = chart.series[i];
      for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
        std::snprintf(buf, sizeof buf, "%.1f,%.1f ", sx(s.x[k]), sy(s.y[k]));
        points += buf;
        std::snprintf(buf, sizeof buf, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"3\" fill=\"%s\"/>",
                      sx(s.x[k]), sy(s.y[k]), colour);
        svg += buf;
      }
      svg += "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" + std::string(colour) +
             "\" points=\"" + points + "\"/>";
    }
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%g\" y=\"%g\" width=\"10\" height=\"10\" fill=\"%s\"/><text x=\"%g\" "
                  "y=\"%g\">",
                  kWidth - 170, kTop + 14.0 * static_cast<double>(i), colour, kWidth - 156,
                  kTop + 9 + 14.0 * static_cast<double>(i));
    svg += buf + escape_html(chart.series[i].name) + "</text>";
  }
  return svg + "</svg>";
}

std::string report_html(const std::vector<TableSummary>& summaries, const json& manifest) {
  std::string html =
      "<!doctype html><html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" "
      "content=\"width=device-width, initial-scale=1\"><title>casevac replication report</title>"
      "<style>body{font-family:system-ui,sans-serif;max-width:70rem;margin:auto;padding:1rem;"
      "color:#1d2430}table{border-collapse:collapse;margin:.5rem 0 1rem}td,th{border:1px solid "
      "#ccd;padding:.2rem .45rem;font-variant-numeric:tabular-nums}td{text-align:right}"
      "td:first-child{text-align:left}th{background:#eef1f6}.paper{color:#555;background:#fafafa}"
      "ul{line-height:1.4}.charts{display:flex;flex-wrap:wrap;gap:1rem}</style></head><body>"
      "<h1>casevac replication report</h1><ul>";
  for (const std::string& line : manifest_lines(manifest))
    html += "<li>" + escape_html(line) + "</li>";
  html += "</ul><p>" + std::string(kIntervalNote) + "</p>";
  for (const TableSummary& s : summaries) {
    html += "<h2>" + escape_html(table_heading(s)) + "</h2><ul>";
    for (const std::string& line : s.setup) html += "<li>" + escape_html(line) + "</li>";
    html += "</ul>";
    for (const Block& block : s.blocks) {
      if (!block.heading.empty()) html += "<h3>" + escape_html(block.heading) + "</h3>";
      const bool paper = has_published(block);
      html += "<table><tr><th></th>";
      for (const std::string& column : block.columns) {
        html += "<th>" + escape_html(column) + (paper ? " (ours)</th><th>paper</th>" : "</th>");
      }
      html += "</tr>";
      for (const Line& line : block.lines) {
        html += "<tr><td>" + escape_html(line.label) + "</td>";
        for (std::size_t c = 0; c < line.ours.size(); ++c) {
          html += "<td>" + escape_html(ours_text(line, c)) + "</td>";
          if (paper) html += "<td class=\"paper\">" + escape_html(paper_text(line, c)) + "</td>";
        }
        html += "</tr>";
      }
      html += "</table>";
    }
    if (!s.differences.empty()) {
      html += "<p>Where and why ours differ:</p><ul>";
      for (const std::string& line : s.differences) html += "<li>" + escape_html(line) + "</li>";
      html += "</ul>";
    }
    if (!s.charts.empty()) {
      html += "<div class=\"charts\">";
      for (const Chart& chart : s.charts) html += chart_svg(chart);
      html += "</div>";
    }
  }
  return html + "</body></html>\n";
}

Result<LoadedRun> load_run(const std::string& dir, bool strict) {
  LoadedRun run;
  CASEVAC_TRY(run.lock, DirectoryLock::acquire(dir, dir, DirectoryLock::Mode::kShared));
  CASEVAC_TRY(const ManifestFile manifest, read_manifest(dir, strict));
  run.manifest = manifest.manifest;
  CASEVAC_TRY(const ReplicateRequest request, request_from_manifest(run.manifest));
  CASEVAC_TRY(run.plan, make_plan(request.tables, request.profiles, request.settings));
  const std::filesystem::path units = std::filesystem::path(dir) / "units.jsonl";
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::symlink_status(units, ec))) {
    CASEVAC_TRY(UnitsText text, read_units(units.string(), run.plan, strict, manifest.sealed));
    run.records = std::move(text.records);
    run.skipped_lines = text.corrupt.size();
  }
  return run;
}

Result<Ok> write_report(const std::string& dir, const std::vector<TableSummary>& summaries,
                        const json& manifest) {
  const std::filesystem::path base(dir);
  CASEVAC_CHECK_OK(write_file_atomically(base / "report.md", report_markdown(summaries, manifest)));
  for (const TableSummary& summary : summaries) {
    for (const Chart& chart : summary.charts) {
      if (chart.file.empty()) continue;
      CASEVAC_CHECK_OK(write_file_atomically(
          base / (chart.file + "-" + summary.profile + ".svg"),
          "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + chart_svg(chart) + "\n"));
    }
  }
  return write_file_atomically(base / "report.html", report_html(summaries, manifest));
}

}  // namespace casevac::cli
