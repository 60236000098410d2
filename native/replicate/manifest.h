// A replication's identity: which tables, profiles, settings and seed, written to
// DIR/manifest.json with the build and machine that ran it. `report` and `merge` rebuild the
// plan from it; resuming and merging refuse directories whose identity differs.
#pragma once

#include <nlohmann/json.hpp>

#include "experiment.h"
#include "runner.h"

namespace casevac::cli {

struct ReplicateRequest {
  std::vector<int> tables;
  std::vector<Profile> profiles;
  ReplicateSettings settings;
  Shard shard;
};

/// The manifest of a run of `request` by this build on this machine.
nlohmann::json make_manifest(const ReplicateRequest& request, int jobs);

/// The request a manifest describes, or an error naming the bad field.
Result<ReplicateRequest> request_from_manifest(const nlohmann::json& manifest);

/// Reads DIR/manifest.json.
Result<nlohmann::json> read_manifest(const std::string& dir);

/// The fields of `manifest` that must agree for runs to be resumed or merged (the shard aside):
/// its request and version, and for the DQN tables (2, 6) the SIMD instruction sets, since the
/// network's float32 sums, and so its games, differ between SIMD widths.
std::vector<std::string> identity_fields(const nlohmann::json& manifest);

}  // namespace casevac::cli
