// Method profiles. `reference` reproduces the authors' code, bugs included
// (../shared/spec/reference-implementation.md), to reproduce the published tables; `paper` is the
// method as the paper describes it. A profile is data: a method's config aggregate whose switches
// are named for what differs and commented with the spec id they come from (T2, D1, O4 ...).
// Which profiles a method has is its registry entry's business (session/registry.h).
#pragma once

#include <array>
#include <optional>
#include <string_view>

namespace casevac {

enum class Profile { kReference, kPaper };

inline constexpr std::array<std::string_view, 2> kProfileNames{"reference", "paper"};

/// "reference" or "paper".
constexpr std::string_view profile_name(Profile profile) {
  return kProfileNames[static_cast<int>(profile)];
}

/// The profile named `name`, if any.
constexpr std::optional<Profile> parse_profile(std::string_view name) {
  for (std::size_t i = 0; i < kProfileNames.size(); ++i) {
    if (kProfileNames[i] == name) return static_cast<Profile>(i);
  }
  return std::nullopt;
}

}  // namespace casevac
