#include "replicate/engine/manifest.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <thread>

#include <Eigen/Core>

#include "build_info.h"
#include "casevac/game/rng.h"
#include "casevac/game/strict_json.h"
#include "casevac/methods/json_forms.h"
#include "casevac/methods/registry.h"
#include "io/files.h"
#include "io/machine.h"
#include "replicate/engine/run_directory.h"
#include "replicate/engine/units_file.h"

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
  json manifest = {
      {"casevac_version", CASEVAC_VERSION},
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
  // The comparison's request, only in its runs' manifests (those of Tables 1-8 stay as they were).
  if (std::find(request.tables.begin(), request.tables.end(), kCompareTable) !=
      request.tables.end()) {
    manifest["settings"]["compare"] = {
        {"scenarios", s.compare.scenarios},
        {"adversaries", s.compare.adversaries},
        {"methods", s.compare.methods},
        {"games", s.compare.games ? json(*s.compare.games) : json()}};
  }
  seal_manifest(manifest);
  return manifest;
}

namespace {

// settings.compare: the scenarios as objects, and lists of strings; in the manifest of every run
// of the comparison (`wanted`), and in no other.
Result<CompareSettings> compare_from_manifest(const json& settings, bool wanted) {
  const auto bad = [](const std::string& field, const std::string& expected) {
    return invalid_input("manifest.json: field 'settings.compare" + field +
                         "' is missing or malformed (expected " + expected + ")");
  };
  if (!wanted && !settings.contains("compare")) return CompareSettings{};
  if (!wanted) return bad("", "absent: the run has no comparison");
  if (!settings.contains("compare") || !settings["compare"].is_object())
    return bad("", "an object");
  const json& c = settings["compare"];
  CompareSettings compare;
  if (!c.contains("scenarios") || !c["scenarios"].is_array()) return bad(".scenarios", "a list");
  for (const json& scenario : c["scenarios"]) {
    if (!scenario.is_object()) return bad(".scenarios", "a list of scenario objects");
    compare.scenarios.push_back(scenario);
  }
  const auto strings = [&](const char* field, std::vector<std::string>& target) -> Result<Ok> {
    if (!c.contains(field) || !c[field].is_array())
      return bad(std::string(".") + field, "a list of strings");
    target.clear();
    for (const json& item : c[field]) {
      if (!item.is_string()) return bad(std::string(".") + field, "a list of strings");
      target.push_back(item.get<std::string>());
    }
    return Ok{};
  };
  CASEVAC_CHECK_OK(strings("adversaries", compare.adversaries));
  CASEVAC_CHECK_OK(strings("methods", compare.methods));
  if (!c.contains("games")) return bad(".games", "null or a count");
  if (!c["games"].is_null()) {
    const auto games = small_integer(c["games"]);
    if (!games || *games < 1 || *games > kMaxUnitsPerColumn) {
      return bad(".games", "null or 1.." + std::to_string(kMaxUnitsPerColumn));
    }
    compare.games = *games;
  }
  return compare;
}

}  // namespace

Result<ReplicateRequest> request_from_manifest(const json& m) {
  auto bad = [](const std::string& field, const std::string& expected) {
    return invalid_input("manifest.json: field '" + field + "' is missing or malformed (expected " +
                         expected + ")");
  };
  ReplicateRequest r;
  if (!m.contains("tables") || !m["tables"].is_array() || m["tables"].empty()) {
    return bad("tables", "a list of table numbers");
  }
  for (const json& t : m["tables"]) {
    const auto table = small_integer(t);
    if (!table || *table < 1 || *table > kCompareTable ||
        std::find(r.tables.begin(), r.tables.end(), *table) != r.tables.end()) {
      return bad("tables", "distinct table numbers 1-" + std::to_string(kCompareTable));
    }
    r.tables.push_back(*table);
  }
  if (!m.contains("profiles") || !m["profiles"].is_array() || m["profiles"].empty()) {
    return bad("profiles", "a list of profile names");
  }
  for (const json& p : m["profiles"]) {
    const auto profile = p.is_string() ? parse_profile(p.get<std::string>()) : std::nullopt;
    if (!profile || std::find(r.profiles.begin(), r.profiles.end(), *profile) != r.profiles.end()) {
      return bad("profiles", "distinct profile names");
    }
    r.profiles.push_back(*profile);
  }
  const auto seed = m.contains("seed") && m["seed"].is_string()
                        ? parse_seed(m["seed"].get<std::string>())
                        : Result<uint64_t>(invalid_input(""));
  if (!seed) return bad("seed", "a string of decimal digits, 0 .. 2^64-1");
  r.settings.seed = *seed;
  if (!m.contains("settings") || !m["settings"].is_object()) return bad("settings", "an object");
  const json& s = m["settings"];
  const auto count = [&](const char* field, std::optional<int>& target) -> Result<Ok> {
    if (!s.contains(field) || s[field].is_null()) return Ok{};
    const auto value = small_integer(s[field]);
    if (!value || *value < 1 || *value > kMaxUnitsPerColumn) {
      return bad(std::string("settings.") + field,
                 "null or 1.." + std::to_string(kMaxUnitsPerColumn));
    }
    target = *value;
    return Ok{};
  };
  CASEVAC_CHECK_OK(count("trials", r.settings.trials));
  CASEVAC_CHECK_OK(count("replications", r.settings.replications));
  if (!s.contains("quick") || !s["quick"].is_boolean())
    return bad("settings.quick", "true or false");
  r.settings.quick = s["quick"].get<bool>();
  if (!s.contains("observations") || !s["observations"].is_array()) {
    return bad("settings.observations", "a list of observation counts");
  }
  for (const json& k : s["observations"]) {
    const auto observations = small_integer(k);
    if (!observations || *observations < 1 || *observations > kMaxObservations) {
      return bad("settings.observations", "counts 1.." + std::to_string(kMaxObservations));
    }
    r.settings.observations.push_back(*observations);
  }
  if (!s.contains("estimate") || !s["estimate"].is_string() ||
      (s["estimate"] != "per-run" && s["estimate"] != "per-replication")) {
    return bad("settings.estimate", "\"per-run\" or \"per-replication\"");
  }
  r.settings.estimate = s["estimate"].get<std::string>();
  const bool compares =
      std::find(r.tables.begin(), r.tables.end(), kCompareTable) != r.tables.end();
  CASEVAC_TRY(r.settings.compare, compare_from_manifest(s, compares));
  if (!m.contains("shard") || !m["shard"].is_string()) return bad("shard", "\"K/N\"");
  auto shard = parse_shard(m["shard"].get<std::string>());
  if (!shard) return bad("shard", "\"K/N\" with 0 <= K < N");
  r.shard = *shard;
  return r;
}

namespace {

// The fields casevac writes in a manifest's objects: the object's path, its JSON pointer and
// its fields.
struct KnownFields {
  const char* path;
  const char* pointer;
  std::vector<std::string> names;
};

const std::vector<KnownFields>& known_fields() {
  static const std::vector<KnownFields> fields{
      {"",
       "",
       {"casevac_version", "git_revision", "compiler", "build_type", "simd", "machine", "seed",
        "profiles", "tables", "settings", "shard", "jobs", "command_line", "merged_from",
        "identity_digest"}},
      {"machine", "/machine", {"hostname", "hardware_threads"}},
      {"settings",
       "/settings",
       {"trials", "replications", "quick", "observations", "estimate", "compare"}},
      {"settings.compare", "/settings/compare", {"scenarios", "adversaries", "methods", "games"}}};
  return fields;
}

// The fields a manifest holds that casevac does not write, as "PATH: unknown field".
std::vector<std::string> unknown_fields(const json& manifest) {
  std::vector<std::string> found;
  for (const KnownFields& known : known_fields()) {
    const json::json_pointer pointer(known.pointer);
    if (!manifest.contains(pointer) || !manifest.at(pointer).is_object()) continue;
    for (const auto& item : manifest.at(pointer).items()) {
      if (std::find(known.names.begin(), known.names.end(), item.key()) == known.names.end()) {
        found.push_back(json_member(known.path, item.key()) + ": unknown field");
      }
    }
  }
  return found;
}

std::string identity_digest(const json& manifest) {
  json identity = json::object();
  for (const char* field :
       {"casevac_version", "seed", "profiles", "tables", "settings", "shard", "simd"}) {
    identity[field] = manifest.value(field, json());
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(derive_seed(0, dump(identity))));
  return hex;
}

}  // namespace

void seal_manifest(json& manifest) {
  manifest["identity_digest"] = identity_digest(manifest);
}

Result<std::string> manifest_text(const json& manifest) {
  std::string text = dump(manifest, 2) + "\n";
  if (text.size() > kMaxInputBytes) {
    return Error{ErrorCode::kLimitExceeded,
                 "manifest.json: would be " + std::to_string(text.size()) +
                     " bytes, longer than the " + std::to_string(kMaxInputBytes >> 20) +
                     " MiB that reading a run back allows (a comparison's manifest holds its "
                     "scenarios: use smaller scenario files)"};
  }
  return text;
}

Result<ManifestFile> read_manifest(const std::string& dir, bool strict) {
  const std::string path = (std::filesystem::path(dir) / "manifest.json").string();
  CASEVAC_TRY(const std::string text, read_own_file(path, kMaxInputBytes));
  return parse_manifest(text, path, strict);
}

Result<ManifestFile> parse_manifest(std::string_view text, const std::string& path, bool strict) {
  auto parsed = parse_strict_json(text);
  if (!parsed) return Error{parsed.error().code, path + ": " + parsed.error().message};
  ManifestFile file;
  file.manifest = std::move(parsed->value);
  if (!file.manifest.is_object()) return invalid_input(path + ": not a JSON object");
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) {
    CASEVAC_CHECK_OK(
        corruption(path + ": starts with a byte-order mark, which casevac never writes", strict));
  }
  for (const std::string& duplicate : parsed->duplicates) {
    CASEVAC_CHECK_OK(corruption(path + ": " + duplicate, strict));
  }
  for (const std::string& unknown : unknown_fields(file.manifest)) {
    CASEVAC_CHECK_OK(corruption(path + ": " + unknown, strict));
  }
  const json version = file.manifest.value("casevac_version", json());
  if (version != CASEVAC_VERSION) {
    CASEVAC_CHECK_OK(corruption(path + ": casevac_version: written by casevac " + dump(version) +
                                    ", this is casevac " + CASEVAC_VERSION,
                                strict));
  }
  const json digest = file.manifest.value("identity_digest", json());
  file.sealed = !digest.is_null();
  file.intact = file.sealed && digest == identity_digest(file.manifest);
  if (file.sealed && !file.intact) {
    CASEVAC_CHECK_OK(corruption(path +
                                    ": identity_digest: does not match the run's identity fields "
                                    "(casevac_version, seed, profiles, tables, settings, shard, "
                                    "simd): one was edited after the run wrote it",
                                strict));
  }
  return file;
}

}  // namespace casevac::cli
