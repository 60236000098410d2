#include "casevac/session/share.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <map>

#include <nlohmann/json.hpp>

#include "casevac/game/input_limits.h"
#include "casevac/game/scenario.h"
#include "casevac/game/strict_json.h"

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
    if (value < 0)
      return invalid_input("custom: not base64url text (got " + in_quotes(std::string(1, c)) + ")");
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
    CASEVAC_TRY(
        std::string value,
        form_decoded(eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1)));
    if (fields.count(key) != 0)
      return invalid_input("link: field " + in_quotes(key) + " given twice");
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

Result<std::vector<int>> moves_field(const std::string& text) {
  constexpr std::string_view kLetters = "URDL";
  if (text.size() > static_cast<std::size_t>(kMaxSharedSteps)) {
    return invalid_input("moves: more than " + std::to_string(kMaxSharedSteps) + " moves");
  }
  std::vector<int> moves;
  for (const char c : text) {
    const std::size_t action = kLetters.find(c);
    if (action == std::string_view::npos) {
      return invalid_input("moves: letters U, R, D and L only (got " +
                           in_quotes(std::string(1, c)) + ")");
    }
    moves.push_back(static_cast<int>(action));
  }
  return moves;
}

Result<Ok> check_scenario(SharedRun& shared, const std::map<std::string, std::string>& fields,
                          std::span<const std::string> scenarios) {
  const std::string& scenario = shared.run.scenario;
  if (scenario.empty()) return invalid_input("scenario: missing from the link");
  const bool custom = scenario == "custom";
  if (custom != (fields.count("custom") != 0)) {
    return invalid_input(custom ? "custom: missing (the link's scenario is custom)"
                                : "custom: given, but the link's scenario is not custom");
  }
  if (custom) {
    CASEVAC_TRY(shared.custom_json, base64url_decoded(fields.at("custom")));
    auto parsed = parse_scenario(shared.custom_json);
    if (!parsed) return invalid_input("custom scenario: " + parsed.error().message);
    return Ok{};
  }
  std::string names;
  for (const std::string& name : scenarios) {
    if (name == scenario) return Ok{};
    names += name + ", ";
  }
  return invalid_input("scenario: unknown scenario " + in_quotes(scenario) +
                       " (available: " + names + "custom)");
}

// The fields that are the page's own, not the run request's.
constexpr std::string_view kPageFields[] = {"custom", "trained", "t", "moves"};

bool is_page_field(const std::string& key) {
  return std::find(std::begin(kPageFields), std::end(kPageFields), key) != std::end(kPageFields);
}

// application/x-www-form-urlencoded, as URLSearchParams writes it.
std::string form_encoded(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '*' || c == '-' || c == '.' || c == '_') {
      out += c;
    } else if (c == ' ') {
      out += '+';
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

std::string base64url_encoded(std::string_view bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  uint32_t bits = 0;
  int held = 0;
  for (const char c : bytes) {
    bits = (bits << 8) | static_cast<unsigned char>(c);
    held += 8;
    while (held >= 6) {
      held -= 6;
      out += kAlphabet[(bits >> held) & 63];
    }
  }
  if (held > 0) out += kAlphabet[(bits << (6 - held)) & 63];
  return out;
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
  if (fields.empty()) return std::optional<SharedRun>();
  RunFields request;
  for (const auto& [key, value] : fields) {
    if (!is_page_field(key)) request.emplace_back(key, value);
  }
  SharedRun shared;
  auto run = parse_run_fields(request);
  if (!run) {
    const std::string& message = run.error().message;
    return invalid_input(message.rfind("unknown field", 0) == 0 ? "link: " + message : message);
  }
  shared.run = std::move(run).value();
  CASEVAC_CHECK_OK(check_scenario(shared, fields, scenarios));
  CASEVAC_CHECK_OK(check_params(*find_method(shared.run.method).value(), shared.run.params));
  const auto text = [&](const char* key, const char* fallback) {
    const auto it = fields.find(key);
    return it == fields.end() ? std::string(fallback) : it->second;
  };
  CASEVAC_TRY(shared.trained, integer_field(text("trained", "0"), "trained", 0, kMaxEpochs));
  if (fields.count("t") != 0 && fields.count("moves") != 0) {
    return invalid_input("t: a link holds the game's length or its moves, not both");
  }
  CASEVAC_TRY(shared.t, integer_field(text("t", "0"), "t", 0, kMaxSharedSteps));
  CASEVAC_TRY(shared.moves, moves_field(text("moves", "")));
  return std::optional<SharedRun>(std::move(shared));
}

std::string shared_run_json(const SharedRun& shared) {
  nlohmann::json run = nlohmann::json::object();
  for (const auto& [key, value] : run_fields(shared.run)) run[key] = value;
  return nlohmann::json{{"run", run},
                        {"custom_json", shared.custom_json},
                        {"trained", shared.trained},
                        {"t", shared.t},
                        {"moves", shared.moves}}
      .dump();
}

Result<SharedRun> parse_shared_run_json(std::string_view json) {
  CASEVAC_TRY(const StrictJson parsed, parse_strict_json(json));
  const nlohmann::json& j = parsed.value;
  if (!j.is_object() || !j.contains("run") || !j["run"].is_object()) {
    return invalid_input("shared run: must be an object with a run object");
  }
  SharedRun shared;
  CASEVAC_TRY(shared.run, parse_run_spec_json(j["run"].dump()));
  const auto string_of = [&](const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  shared.custom_json = string_of("custom_json");
  if (j.contains("trained") && j["trained"].is_number_integer()) {
    shared.trained = std::clamp(j["trained"].get<int>(), 0, kMaxEpochs);
  }
  if (j.contains("t") && j["t"].is_number_integer()) {
    shared.t = std::clamp(j["t"].get<int>(), 0, kMaxSharedSteps);
  }
  if (j.contains("moves") && j["moves"].is_array()) {
    for (const auto& move : j["moves"]) {
      if (!move.is_number_integer() || move.get<int>() < 0 || move.get<int>() >= kActionCount) {
        return invalid_input("shared run: moves must be actions 0-3");
      }
      shared.moves.push_back(move.get<int>());
    }
  }
  return shared;
}

std::string share_hash(const SharedRun& shared) {
  std::string hash;
  const auto add = [&hash](std::string_view key, std::string_view value) {
    hash.append(hash.empty() ? "#" : "&").append(key).append("=").append(form_encoded(value));
  };
  for (const auto& [key, value] : run_fields(shared.run)) add(key, value);
  if (shared.run.scenario == "custom") {
    const auto spec = parse_scenario_spec(shared.custom_json);
    add("custom", base64url_encoded(spec ? scenario_to_compact_json(*spec) : shared.custom_json));
  }
  if (shared.trained > 0) add("trained", std::to_string(shared.trained));
  constexpr std::string_view kLetters = "URDL";
  if (!shared.moves.empty()) {
    std::string letters;
    for (int action : shared.moves) letters += kLetters[static_cast<std::size_t>(action) & 3];
    add("moves", letters);
  } else if (shared.t > 0) {
    add("t", std::to_string(shared.t));
  }
  return hash;
}

}  // namespace casevac
