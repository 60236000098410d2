// `casevac score`: the exact value of any stationary policy on a scenario's game (a policy file,
// core/casevac/game/policy_file.h: one action per state of the exact model), beside the exact
// optimum, so that an agent trained anywhere gets its exact regret.
#include <iostream>
#include <memory>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "casevac/game/exact.h"
#include "casevac/game/policy_file.h"
#include "casevac/methods/json_forms.h"
#include "cli/commands.h"
#include "cli/flags.h"
#include "io/errors.h"
#include "io/files.h"
#include "io/machine.h"
#include "io/scenario_files.h"
#include "io/text.h"

namespace casevac::cli {
namespace {

using nlohmann::json;

struct ScoreOptions {
  std::string scenario;
  std::string policy;
  std::string adversary = "scenario";
  bool json = false;
};

int score_failed(const Error& error) {
  return report_error("score", error);
}

// The score of the policy file on the game, and the game's optimum.
Result<json> score(const ScoreOptions& options) {
  CASEVAC_TRY(const Scenario base, load_scenario_file(options.scenario));
  CASEVAC_TRY(const Scenario game, with_adversary(base, options.adversary));
  CASEVAC_TRY(const std::string text, read_file(options.policy));
  auto actions = parse_policy(text);
  if (!actions) return invalid_input(options.policy + ": " + actions.error().message);
  const ExactOptions limits = exact_options();
  CASEVAC_TRY(const ExactModel model, ExactModel::build(game, default_rules(game), limits));
  if (auto checked = check_policy(model, *actions); !checked) {
    return invalid_input(options.policy + ": " + checked.error().message);
  }
  CASEVAC_TRY(const PolicyEvaluation evaluation, evaluate_policy(model, *actions, limits));
  CASEVAC_TRY(const ExactSolution optimum, solve_optimum(model, limits));
  const json expected = finite_or_null(evaluation.expected_return);
  return json{
      {"scenario", game.name()},
      {"scenario_file", options.scenario},
      {"adversary", movement_label(game)},
      {"policy_file", options.policy},
      {"states", model.state_count()},
      {"expected_return", expected},
      {"success_probability", evaluation.success_probability},
      {"reward_probability", evaluation.reward_probability},
      {"termination_probability", evaluation.termination_probability},
      {"always_terminates", evaluation.always_terminates},
      {"successful", evaluation.success_probability >= kSuccessfulPolicy},
      {"exact_optimum", optimum.expected_return},
      {"regret", expected.is_null() ? json(nullptr)
                                    : json(optimum.expected_return - evaluation.expected_return)}};
}

int run_score(const ScoreOptions& options) {
  auto scored = score(options);
  if (!scored) return score_failed(scored.error());
  if (options.json) {
    std::cout << dump(*scored) << "\n";
    return kExitOk;
  }
  for (const auto& [key, value] : scored->items()) {
    std::cout << key << ": "
              << (value.is_string()         ? one_line(value.get<std::string>())
                  : value.is_number_float() ? fixed(value.get<double>())
                                            : dump(value))
              << "\n";
  }
  return kExitOk;
}

}  // namespace

void add_score_command(CLI::App& app, std::function<int()>& run) {
  auto options = std::make_shared<ScoreOptions>();
  CLI::App* command = app.add_subcommand(
      "score",
      "The exact value of a stationary policy (a policy file) on a scenario's game, and "
      "its regret against the exact optimum");
  command->add_option("--scenario", options->scenario, "Scenario file (JSON)")
      ->required()
      ->check(non_empty_path());
  command
      ->add_option("--policy", options->policy,
                   "Policy file: {\"format\": \"casevac-policy\", \"version\": 1, \"states\": "
                   "N, \"actions\": \"URDL...\"}, one action per exact model state")
      ->required()
      ->check(non_empty_path());
  command->add_option("--adversary", options->adversary,
                      "scenario (its own, the default), clockwise, counterclockwise or random");
  command->add_flag("--json", options->json, "Print one JSON object");
  command->callback([options, &run] { run = [options] { return run_score(*options); }; });
}

}  // namespace casevac::cli
