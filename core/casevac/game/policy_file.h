// A stationary policy as a file, one action per state of the exact model (exact.h's state index),
// so that a policy trained anywhere (an agent in Python, another tool) is scored exactly, by
// `casevac score` and casevac.evaluate_policy. JSON, one object:
//   {"format": "casevac-policy", "version": 1, "states": N, "actions": "URDL..."}
// `actions` holds N letters, U R D L (up, right, down, left), the action of state 0 first.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/exact.h"

namespace casevac {

/// The actions of a policy file; errors name the field ("actions: letter 7 is 'X' ...").
Result<std::vector<Action>> parse_policy(std::string_view json);

/// The policy file of `actions`.
std::string policy_json(std::span<const Action> actions);

/// Ok when `actions` holds one action per state of `model`, each legal there; else the first
/// state that does not, by index and UAV cell.
Result<Ok> check_policy(const ExactModel& model, std::span<const Action> actions);

}  // namespace casevac
