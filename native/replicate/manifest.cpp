#include "manifest.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include <Eigen/Core>

#include "build_info.h"
#include "cli_support.h"

namespace casevac::cli {

using nlohmann::json;

std::vector<std::string> identity_fields(const json& manifest) {
  std::vector<std::string> fields{"casevac_version", "seed", "profiles", "tables", "settings"};
  const json tables = manifest.value("tables", json::array());
  const auto has = [&](int table) {
    return std::find(tables.begin(), tables.end(), table) != tables.end();
  };
  if (has(2) || has(6)) fields.push_back("simd");  // the DQN's float sums follow the SIMD width
  return fields;
}

json make_manifest(const ReplicateRequest& request, int jobs) {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  json profiles = json::array();
  for (Profile p : request.profiles) profiles.push_back(profile_name(p));
  const ReplicateSettings& s = request.settings;
  return {{"casevac_version", CASEVAC_VERSION},
          {"git_revision", CASEVAC_GIT_REVISION},
          {"compiler", CASEVAC_COMPILER},
          {"build_type", CASEVAC_BUILD_TYPE},
          {"simd", Eigen::SimdInstructionSetsInUse()},
          {"machine", {{"hostname", host}, {"hardware_threads", std::thread::hardware_concurrency()}}},
          {"seed", std::to_string(s.seed)},
          {"profiles", profiles},
          {"tables", request.tables},
          {"settings",
           {{"trials", s.trials ? json(*s.trials) : json()},
            {"replications", s.replications ? json(*s.replications) : json()},
            {"quick", s.quick},
            {"observations", s.observations},
            {"estimate", s.estimate}}},
          {"shard", std::to_string(request.shard.index) + "/" + std::to_string(request.shard.count)},
          {"jobs", jobs},
          {"command_line", invocation()}};
}

Result<ReplicateRequest> request_from_manifest(const json& m) {
  auto bad = [](const std::string& field) {
    return invalid_input("manifest.json: missing or malformed field '" + field + "'");
  };
  ReplicateRequest r;
  if (!m.contains("tables") || !m["tables"].is_array()) return bad("tables");
  for (const json& t : m["tables"]) {
    if (!t.is_number_integer()) return bad("tables");
    r.tables.push_back(t.get<int>());
  }
  if (!m.contains("profiles") || !m["profiles"].is_array()) return bad("profiles");
  for (const json& p : m["profiles"]) {
    const auto profile = p.is_string() ? parse_profile(p.get<std::string>()) : std::nullopt;
    if (!profile) return bad("profiles");
    r.profiles.push_back(*profile);
  }
  if (!m.contains("seed") || !m["seed"].is_string()) return bad("seed");
  r.settings.seed = std::stoull(m["seed"].get<std::string>());
  if (!m.contains("settings") || !m["settings"].is_object()) return bad("settings");
  const json& s = m["settings"];
  if (s.value("trials", json()).is_number_integer()) r.settings.trials = s["trials"].get<int>();
  if (s.value("replications", json()).is_number_integer()) {
    r.settings.replications = s["replications"].get<int>();
  }
  r.settings.quick = s.value("quick", false);
  r.settings.observations = s.value("observations", std::vector<int>{});
  r.settings.estimate = s.value("estimate", std::string("per-run"));
  CASEVAC_TRY(r.shard, parse_shard(m.value("shard", std::string("0/1"))));
  return r;
}

Result<json> read_manifest(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "manifest.json").string();
  CASEVAC_TRY(const std::string text, read_file(path));
  const json manifest = json::parse(text, nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object()) {
    return invalid_input(path + ": malformed JSON");
  }
  return manifest;
}

}  // namespace casevac::cli
