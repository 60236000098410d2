// A replication's identity: which tables, profiles, settings and seed, written to
// DIR/manifest.json with the build and machine that ran it. `report` and `merge` rebuild the
// plan from it; resuming and merging refuse directories whose identity differs.
#pragma once

#include <nlohmann/json.hpp>

#include "replicate/engine/plan.h"
#include "replicate/engine/table.h"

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

/// A run directory's manifest.json as read back.
struct ManifestFile {
  nlohmann::json manifest;
  bool sealed = false;  ///< it holds an identity_digest (manifests of earlier casevacs do not)
  bool intact = true;   ///< sealed, and the digest matches: no identity field was edited
};

/// Reads DIR/manifest.json (casevac's own: a regular file within the input limits). What it can
/// read past is a corruption (see run_directory.h: a warning, or with `strict` an error): a
/// byte-order mark, a key given twice, a field casevac does not write, another casevac version,
/// and identity fields that no longer match the identity_digest written with them.
Result<ManifestFile> read_manifest(const std::string& dir, bool strict);

/// The same reading of a manifest's text, `path` naming it in messages.
Result<ManifestFile> parse_manifest(std::string_view text, const std::string& path, bool strict);

/// Writes the manifest's identity_digest: a hash of its identity fields and shard, so that an
/// edit to any of them (settings.quick flipped, another seed) is found when it is read back.
void seal_manifest(nlohmann::json& manifest);

/// The manifest.json text of `manifest`, or an error when it is longer than the input limit
/// that reading it back holds to (a comparison's manifest holds its scenarios).
Result<std::string> manifest_text(const nlohmann::json& manifest);

/// The fields of `manifest` that must agree for runs to be resumed or merged (the shard aside):
/// its request and version, and for the DQN tables (2, 6) the SIMD instruction sets, since the
/// network's float32 sums, and so its games, differ between SIMD widths.
std::vector<std::string> identity_fields(const nlohmann::json& manifest);

}  // namespace casevac::cli
