// Method profiles. `reference` reproduces the authors' code, bugs included
// (../shared/spec/reference-implementation.md), to reproduce the published tables; `paper` is the
// method as the paper describes it; `improved` is the method as a careful practitioner builds it
// today, to answer the paper's question honestly. A profile is data: a method's config aggregate
// whose switches are named for what differs and commented with the spec id they come from (T2, D1,
// O4 ...). Which profiles a method has is its registry entry's business (methods/registry.h).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace casevac {

enum class Profile { kReference, kPaper, kImproved };

inline constexpr std::array<std::string_view, 3> kProfileNames{"reference", "paper", "improved"};

/// "reference", "paper" or "improved".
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

/// "reference, paper, improved": every profile's name, for messages.
inline std::string profile_names() {
  std::string names;
  for (std::string_view name : kProfileNames)
    names += (names.empty() ? "" : ", ") + std::string(name);
  return names;
}

}  // namespace casevac
