// Method profiles. Every method has two: `reference` reproduces the authors' code, bugs included
// (../shared/spec/reference-implementation.md), to reproduce the published tables; `paper` is the
// method as the paper describes it. A profile is data: a method's config aggregate whose switches
// are named for what differs and commented with the spec id they come from (T2, D1, O4 ...).
#pragma once

#include <optional>
#include <string_view>

namespace casevac {

enum class Profile { kReference, kPaper };

/// "reference" or "paper".
constexpr std::string_view profile_name(Profile profile) {
  return profile == Profile::kReference ? "reference" : "paper";
}

/// The profile named `name`, if any.
constexpr std::optional<Profile> parse_profile(std::string_view name) {
  if (name == "reference") return Profile::kReference;
  if (name == "paper") return Profile::kPaper;
  return std::nullopt;
}

}  // namespace casevac
