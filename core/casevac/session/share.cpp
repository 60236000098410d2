#include "casevac/session/share.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>

#include "casevac/game/input_limits.h"
#include "casevac/game/rng.h"
#include "casevac/game/scenario.h"
#include "casevac/session/registry.h"

namespace casevac {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// application/x-www-form-urlencoded decoding: '+' is a space, %XX a byte.
Result<std::string> form_decoded(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out += ' ';
    } else if (text[i] != '%') {
      out += text[i];
    } else if (i + 2 < text.size() && hex_digit(text[i + 1]) >= 0 && hex_digit(text[i + 2]) >= 0) {
      out += static_cast<char>(hex_digit(text[i + 1]) * 16 + hex_digit(text[i + 2]));
      i += 2;
    } else {
      return invalid_input("link: a '%' that is not followed by two hex digits");
    }
  }
  return out;
}

// base64url without padding (the page's encoding of a custom scenario), padding tolerated.
Result<std::string> base64url_decoded(std::string_view text) {
  while (!text.empty() && text.back() == '=') text.remove_suffix(1);
  std::string out;
  uint32_t bits = 0;
  int held = 0;
  for (const char c : text) {
    int value = -1;
    if (c >= 'A' && c <= 'Z') value = c - 'A';
    if (c >= 'a' && c <= 'z') value = c - 'a' + 26;
    if (c >= '0' && c <= '9') value = c - '0' + 52;
    if (c == '-' || c == '+') value = 62;
    if (c == '_' || c == '/') value = 63;
    if (value < 0) return invalid_input("custom: not base64url text (got " + in_quotes(std::string(1, c)) + ")");
    bits = (bits << 6) | static_cast<uint32_t>(value);
    held += 6;
    if (held >= 8) {
      held -= 8;
      out += static_cast<char>((bits >> held) & 0xff);
    }
  }
  if (held >= 6) return invalid_input("custom: truncated base64url text");
  return out;
}

// The fields of the hash, each once.
Result<std::map<std::string, std::string>> fields_of(std::string_view hash) {
  if (!hash.empty() && hash.front() == '#') hash.remove_prefix(1);
  std::map<std::string, std::string> fields;
  while (!hash.empty()) {
    const std::size_t amp = hash.find('&');
    const std::string_view pair = hash.substr(0, amp);
    hash = amp == std::string_view::npos ? std::string_view() : hash.substr(amp + 1);
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    CASEVAC_TRY(std::string key, form_decoded(pair.substr(0, eq)));
    CASEVAC_TRY(std::string value,
                form_decoded(eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1)));
    if (fields.count(key) != 0) return invalid_input("link: field " + in_quotes(key) + " given twice");
    fields.emplace(std::move(key), std::move(value));
  }
  return fields;
}

// A decimal integer in min..max, the whole text.
Result<int> integer_field(const std::string& text, const char* field, int min, int max) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() || value < min ||
      value > max) {
    return invalid_input(std::string(field) + ": must be an integer " + std::to_string(min) + ".." +
                         std::to_string(max) + " (got " + in_quotes(text) + ")");
  }
  return value;
}

// A finite number, the whole text (strtod's syntax without leading space).
Result<double> number_field(const std::string& text, const char* field) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || std::isspace(static_cast<unsigned char>(text.front())) ||
      end != text.c_str() + text.size() || !std::isfinite(value)) {
    return invalid_input(std::string(field) + ": must be a number (got " + in_quotes(text) + ")");
  }
  return value;
}

// epochs: a count, or "default" for the profile's own budget.
Result<std::optional<int>> epochs_field(const std::string& text) {
  if (text == "default") return std::optional<int>();
  CASEVAC_TRY(const int epochs, integer_field(text, "epochs", 1, kMaxEpochs));
  return std::optional<int>(epochs);
}

// phi: a number, or "default" for the profile's own.
Result<std::optional<double>> phi_field(const std::string& text) {
  if (text == "default") return std::optional<double>();
  CASEVAC_TRY(const double phi, number_field(text, "phi"));
  return std::optional<double>(phi);
}

Result<std::vector<int>> moves_field(const std::string& text) {
  constexpr std::string_view kLetters = "URDL";
  if (text.size() > static_cast<std::size_t>(kMaxSharedSteps)) {
    return invalid_input("moves: more than " + std::to_string(kMaxSharedSteps) + " moves");
  }
  std::vector<int> moves;
  for (const char c : text) {
    const std::size_t action = kLetters.find(c);
    if (action == std::string_view::npos) {
      return invalid_input("moves: letters U, R, D and L only (got " + in_quotes(std::string(1, c)) + ")");
    }
    moves.push_back(static_cast<int>(action));
  }
  return moves;
}

Result<Ok> check_scenario(SharedRun& run, const std::map<std::string, std::string>& fields,
                          std::span<const std::string> scenarios) {
  const bool custom = run.scenario == "custom";
  if (custom != (fields.count("custom") != 0)) {
    return invalid_input(custom ? "custom: missing (the link's scenario is custom)"
                                : "custom: given, but the link's scenario is not custom");
  }
  if (custom) {
    CASEVAC_TRY(run.custom_json, base64url_decoded(fields.at("custom")));
    auto scenario = parse_scenario(run.custom_json);
    if (!scenario) return invalid_input("custom scenario: " + scenario.error().message);
    return Ok{};
  }
  std::string names;
  for (const std::string& name : scenarios) {
    if (name == run.scenario) return Ok{};
    names += name + ", ";
  }
  return invalid_input("scenario: unknown scenario " + in_quotes(run.scenario) + " (available: " +
                       names + "custom)");
}

Result<Ok> check_method(SharedRun& run, const std::map<std::string, std::string>& fields) {
  CASEVAC_TRY(const MethodEntry* entry, find_method(run.method));
  MethodParams params;
  params.profile = entry->default_profile();
  if (const auto it = fields.find("profile"); it != fields.end()) {
    const auto profile = parse_profile(it->second);
    if (!profile) {
      return invalid_input("profile: unknown profile " + in_quotes(it->second) + " (expected one of " +
                           profile_names() + ")");
    }
    params.profile = *profile;
  }
  run.profile = std::string(profile_name(params.profile));
  params.epochs = run.epochs;
  params.observations = run.observations;
  params.phi = run.phi;
  return check_params(*entry, params);
}

}  // namespace

Result<std::optional<SharedRun>> parse_share_hash(std::string_view hash,
                                                  std::span<const std::string> scenarios) {
  if (hash.size() > kMaxInputBytes) {
    return Error{ErrorCode::kLimitExceeded, "link: " + std::to_string(hash.size()) +
                                                " bytes, longer than the limit of " +
                                                std::to_string(kMaxInputBytes >> 20) + " MiB"};
  }
  CASEVAC_TRY(const auto fields, fields_of(hash));
  if (fields.count("scenario") == 0 && fields.count("method") == 0) return std::optional<SharedRun>();
  for (const auto& [key, value] : fields) {
    static constexpr std::string_view kKnown[] = {"scenario", "custom", "method", "profile",
                                                  "adversary", "epochs", "k", "phi", "seed",
                                                  "trained", "t", "moves"};
    if (std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown)) {
      return invalid_input("link: unknown field " + in_quotes(key));
    }
  }
  const auto text = [&](const char* key, const char* fallback) {
    const auto it = fields.find(key);
    return it == fields.end() ? std::string(fallback) : it->second;
  };
  SharedRun run;
  run.scenario = text("scenario", "");
  run.method = text("method", "");
  if (run.scenario.empty()) return invalid_input("scenario: missing from the link");
  if (run.method.empty()) return invalid_input("method: missing from the link");
  CASEVAC_CHECK_OK(check_scenario(run, fields, scenarios));
  run.adversary = text("adversary", "scenario");
  CASEVAC_CHECK_OK(parse_adversary(run.adversary));
  CASEVAC_TRY(run.epochs, epochs_field(text("epochs", "1000")));
  CASEVAC_TRY(run.observations, integer_field(text("k", "8"), "k", 0, kMaxObservations));
  CASEVAC_TRY(run.phi, phi_field(text("phi", "100000")));
  CASEVAC_CHECK_OK(check_method(run, fields));
  run.seed = text("seed", "1");
  CASEVAC_CHECK_OK(parse_seed(run.seed));
  const std::string trained = text("trained", "0");
  if (trained != "0" && trained != "1") {
    return invalid_input("trained: must be 0 or 1 (got " + in_quotes(trained) + ")");
  }
  run.trained = trained == "1";
  if (fields.count("t") != 0 && fields.count("moves") != 0) {
    return invalid_input("t: a link holds the game's length or its moves, not both");
  }
  CASEVAC_TRY(run.t, integer_field(text("t", "0"), "t", 0, kMaxSharedSteps));
  CASEVAC_TRY(run.moves, moves_field(text("moves", "")));
  return std::optional<SharedRun>(std::move(run));
}

}  // namespace casevac
