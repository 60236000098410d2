#include "cli_support.h"

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <system_error>

#include "build_info.h"

namespace casevac::cli {

Result<std::string> read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return invalid_input(path.string() + ": is a directory, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return invalid_input(path.string() + ": cannot open file");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) return invalid_input(path.string() + ": read error");
  return content.str();
}

Result<Ok> write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) return invalid_input(path.string() + ": cannot write file");
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    if (!out.flush()) return invalid_input(path.string() + ": write error");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    return invalid_input(path.string() + ": cannot move the finished file into place");
  }
  return Ok{};
}

Result<Scenario> load_scenario_file(const std::filesystem::path& path) {
  CASEVAC_TRY(const std::string text, read_file(path));
  auto scenario = parse_scenario(text);
  if (!scenario) return invalid_input(path.string() + ": " + scenario.error().message);
  return scenario;
}

Result<Scenario> with_adversary(const Scenario& scenario, const std::string& adversary) {
  if (adversary == "scenario") return scenario;
  const auto movement = parse_movement(adversary);
  if (!movement) {
    return invalid_input("--adversary: unknown movement '" + adversary +
                         "' (expected scenario, clockwise, counterclockwise or random)");
  }
  return with_movement(scenario, *movement);
}

std::string assets_dir() {
  const char* overridden = std::getenv("CASEVAC_ASSETS");
  return overridden != nullptr && *overridden != '\0' ? overridden : CASEVAC_ASSETS_DIR;
}

std::string fixed(double x, int decimals) {
  if (std::isinf(x)) return x < 0 ? "-inf" : "inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, x);
  return buffer;
}

std::string& invocation() {
  static std::string command_line;
  return command_line;
}

std::string version_line() {
  return std::string("casevac ") + CASEVAC_VERSION + " (git " + CASEVAC_GIT_REVISION + ", " +
         CASEVAC_COMPILER + ", " + CASEVAC_BUILD_TYPE + ")";
}

}  // namespace casevac::cli
