#include "casevac/game/policy_file.h"

#include <nlohmann/json.hpp>

#include "casevac/game/strict_json.h"

namespace casevac {
namespace {

constexpr std::string_view kFormat = "casevac-policy";
constexpr std::string_view kLetters = "URDL";

Error policy_error(const std::string& field, const std::string& problem) {
  return invalid_input("policy: " + field + ": " + problem);
}

}  // namespace

Result<std::vector<Action>> parse_policy(std::string_view text) {
  auto parsed = parse_strict_json(text);
  if (!parsed) return invalid_input("policy: " + parsed.error().message);
  if (!parsed->duplicates.empty()) return invalid_input("policy: " + parsed->duplicates.front());
  const nlohmann::json& j = parsed->value;
  if (!j.is_object()) return invalid_input("policy: must be a JSON object");
  for (const auto& item : j.items()) {
    if (item.key() != "format" && item.key() != "version" && item.key() != "states" &&
        item.key() != "actions") {
      return policy_error(shortened(item.key()), "unknown field");
    }
  }
  if (!j.contains("format") || j["format"] != kFormat) {
    return policy_error("format", "must be \"casevac-policy\"");
  }
  if (!j.contains("version") || j["version"] != 1) return policy_error("version", "must be 1");
  if (!j.contains("states") || !j["states"].is_number_unsigned()) {
    return policy_error("states", "must be the number of states (an integer >= 0)");
  }
  if (!j.contains("actions") || !j["actions"].is_string()) {
    return policy_error("actions", "must be a string of the letters U, R, D and L");
  }
  const std::string& letters = j["actions"].get_ref<const std::string&>();
  if (letters.size() != j["states"].get<uint64_t>()) {
    return policy_error("actions",
                        "holds " + std::to_string(letters.size()) +
                            " letters, not one per state (states: " + j["states"].dump() + ")");
  }
  std::vector<Action> actions;
  actions.reserve(letters.size());
  for (std::size_t i = 0; i < letters.size(); ++i) {
    const std::size_t action = kLetters.find(letters[i]);
    if (action == std::string_view::npos) {
      return policy_error("actions", "letter " + std::to_string(i) + " is " +
                                         in_quotes(std::string(1, letters[i])) +
                                         " (the letters are U, R, D and L)");
    }
    actions.push_back(static_cast<Action>(action));
  }
  return actions;
}

std::string policy_json(std::span<const Action> actions) {
  std::string letters;
  letters.reserve(actions.size());
  for (Action a : actions) letters += kLetters[static_cast<std::size_t>(a)];
  return nlohmann::json{
      {"format", kFormat}, {"version", 1}, {"states", actions.size()}, {"actions", letters}}
      .dump();
}

Result<Ok> check_policy(const ExactModel& model, std::span<const Action> actions) {
  if (actions.size() != static_cast<std::size_t>(model.state_count())) {
    return invalid_input("policy: has " + std::to_string(actions.size()) +
                         " actions, the game's exact model " + std::to_string(model.state_count()) +
                         " states");
  }
  for (int s = 0; s < model.state_count(); ++s) {
    if (!model.legal(s, actions[s])) {
      const Cell cell = model.scenario().grid().cell(model.state_at(s).agent);
      return invalid_input("policy: state " + std::to_string(s) + ": '" +
                           std::string(action_name(actions[s])) + "' leaves the grid at " +
                           to_string(cell));
    }
  }
  return Ok{};
}

}  // namespace casevac
