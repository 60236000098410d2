// Helpers shared by the doctest suites: reading assets (natively and under node, whose build
// maps the real file system with NODERAWFS) and building scenarios inline.
#pragma once

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "casevac/scenario.h"

namespace casevac::testing {

inline std::string assets_dir() { return CASEVAC_ASSETS_DIR; }

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), "cannot open " << path);
  std::ostringstream content;
  content << in.rdbuf();
  return content.str();
}

/// Every scenario file in assets/scenarios/, sorted.
inline std::vector<std::string> scenario_files() {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(assets_dir() + "/scenarios")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// A scenario from assets/scenarios/NAME.json, with an optional movement override.
inline Scenario load_scenario(const std::string& name,
                              std::optional<Movement> movement = std::nullopt) {
  auto scenario = parse_scenario(read_text(assets_dir() + "/scenarios/" + name + ".json"));
  REQUIRE_MESSAGE(scenario.ok(), (scenario.ok() ? "" : scenario.error().message));
  if (!movement) return *scenario;
  auto moved = with_movement(*scenario, *movement);
  REQUIRE_MESSAGE(moved.ok(), (moved.ok() ? "" : moved.error().message));
  return *moved;
}

/// A scenario from inline JSON that must be valid.
inline Scenario scenario_from(const std::string& json) {
  auto scenario = parse_scenario(json);
  REQUIRE_MESSAGE(scenario.ok(), (scenario.ok() ? "" : scenario.error().message));
  return *scenario;
}

/// The error message of inline JSON that must be invalid.
inline std::string error_of(const std::string& json) {
  auto scenario = parse_scenario(json);
  REQUIRE_MESSAGE(!scenario.ok(), "expected an error for: " << json);
  return scenario.error().message;
}

}  // namespace casevac::testing
