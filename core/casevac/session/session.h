// An interactive game for the web page: one scenario, one method, one seed, played step by step.
// The page drives one Session per view through mechanical embind bindings of the plain value
// structs below; the tests drive it natively.
//
// Methods come from the registry (methods/registry.h) by name. Randomness follows `casevac run`
// for the same method and seed, so the command line the page shows reproduces the page's run:
//   training (learners)  the method's own streams of the seed (tabular: "adversary" and
//                        "exploration", as run_tabular_trial; DQN: as run_dqn_replication);
//   the shown game       streams "adversary" and "method" of the seed, fresh at every new game
//                        (the game `casevac run --method optimum` plays): every method shown with
//                        one seed faces the same adversary draws (side-by-side mode);
//   replication i        its own unit seed derive_seed(seed, "replication/i"), whose
//                        `casevac run --seed` is that unit;
//   a comparison's unit  the seed it is given (run_unit; the page's Compare panel gives
//                        `casevac compare`'s, registry.h compare_unit_name).
// A shown game is truncated after 10 n^2 steps when its rules have no step cap, so a learned
// policy that cycles still ends (units follow the CLI exactly). A method that has no move (the
// planner without a plan) ends the shown game as its unit would: the snapshot's status is the
// unit's outcome ("infeasible"), with the reason in `message`.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/methods/registry.h"
#include "casevac/methods/run_spec.h"

namespace casevac {

/// The shown game as the page draws it.
struct Snapshot {
  int size = 0;
  int t = 0;
  int score = 0;
  std::string status;   ///< status_name of the game, or the method's outcome when it ended it
  std::string message;  ///< why the method ended the game ("" otherwise)
  Cell agent;
  std::vector<Cell> adversaries;
  std::vector<bool> collected;  ///< per reward
  uint64_t seed = 0;
  std::string method;
  int epochs = 0;
  int epochs_done = 0;
};

/// What a call of train() played.
struct TrainingSlice {
  std::vector<TrainingEpisode> episodes;
  int epochs = 0;
  int epochs_done = 0;
};

struct OptimumSummary {
  double expected_return = 0;
  double success_probability = 0;
  int states = 0;
};

class Session {
 public:
  Session() = default;
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// The whole setting at once, as the page gives it: the run request `spec` (its scenario field
  /// only names the scenario) on the scenario `scenario_json`, and a new trial with its seed.
  /// The game, and with it the exact optimum solved so far, is kept when the scenario and the
  /// adversary movement are the same as before. On error nothing changes.
  Result<Ok> configure(const RunSpec& spec, std::string_view scenario_json);

  /// Replaces the scenario (validated by the same code as the CLI), keeping the method, its
  /// parameters, the adversary override and the seed, and starts a new trial. On error nothing
  /// changes.
  Result<Ok> load(std::string_view scenario_json);
  bool loaded() const { return game_ != nullptr; }
  /// The scenario played: the loaded one with the adversary override applied.
  const Scenario& scenario() const { return game_->scenario(); }
  /// The loaded scenario as given.
  const Scenario& loaded_scenario() const { return *loaded_; }

  /// Every adversary moves by `movement` (nullopt: each by its own); a new trial starts. Errors
  /// as with_movement (e.g. clockwise on a territory that is not a loop); nothing changes then.
  Result<Ok> set_adversary(std::optional<Movement> movement);
  std::optional<Movement> adversary_override() const { return movement_; }

  /// Chooses the method by registry name and starts a new trial. Errors: unknown name, bad
  /// parameters; the previous method stays then.
  Result<Ok> set_method(std::string_view name, const MethodParams& params);
  const MethodEntry& method() const { return *entry_; }
  const MethodParams& params() const { return params_; }

  /// A new trial with `seed`: the method starts afresh (untrained) and so does the shown game.
  Result<Ok> reset(uint64_t seed);
  uint64_t seed() const { return seed_; }

  /// The shown game restarts from the initial state (training kept).
  void new_game();
  const State& state() const { return state_; }
  /// The shown game (an empty snapshot when no scenario is loaded).
  Snapshot snapshot() const;
  /// The rules of the shown game (the method's, with the display step cap).
  const Rules& rules() const { return shown_rules_; }

  int epochs() const { return method_ ? method_->epochs() : 0; }
  int epochs_done() const { return method_ ? method_->epochs_done() : 0; }
  /// Runs up to `max_epochs` more training epochs. Errors: no scenario, not a learner.
  Result<TrainingSlice> train(int max_epochs);

  /// Plays `action` (the user's move, under any method) or, for nullopt, the method's move.
  /// Errors: no scenario, game over, illegal move, a manual game without a move.
  Result<Ok> step(std::optional<Action> action);

  /// The exact optimum of the scenario under the default rules (computed on first use).
  Result<OptimumSummary> optimum();

  // Overlays of the current state (empty when the method has none).
  Result<std::optional<ActionValues>> action_values();
  /// Per move ahead (1..steps), per cell: the expected number of adversaries there.
  std::vector<std::vector<double>> forecast(int steps) const;
  std::vector<PlannedStep> planned_path() const;
  std::vector<TransitionView> transitions() const;
  /// Per cell: the UAV's visits over this trial's training epochs and shown games.
  const std::vector<int64_t>& visits() const { return visits_; }
  /// The exact value of the policy the shown game plays.
  Result<std::optional<PolicyEvaluation>> evaluation();

  /// The DQN's network, to save (JSON, core/casevac/learn/mlp.h). Errors: no scenario, not a DQN.
  Result<std::string> network_json() const;
  /// The DQN plays a saved network (e.g. `casevac run --save-model`'s) and a new game starts;
  /// its training is over. Errors: no scenario, not a DQN, a malformed network or one for
  /// another grid size; nothing changes then.
  Result<Ok> load_network(std::string_view text);

  /// The unit seed of replication `index`: derive_seed(seed(), "replication/<index>").
  uint64_t replication_seed(int index) const;
  /// Runs the next unit of the current setting (independent of the shown trial) and keeps it;
  /// a new trial, method or scenario clears them.
  Result<UnitOutcome> replicate_next();
  const std::vector<UnitOutcome>& replications() const { return replications_; }
  UnitSummary replication_summary() const { return summarize_units(replications_); }
  /// One unit of the current setting with unit seed `seed`, not kept (as `casevac compare` runs
  /// the units of a column: compare_unit_name's seed).
  Result<UnitOutcome> run_unit(uint64_t seed) const;
  /// The exact optimum the current method's units are scored against (none when it is too
  /// large; the optimum method fails with the limit then): `casevac compare` refuses a column
  /// whose method fails here or in set_method.
  Result<std::optional<double>> unit_optimum() const;

 private:
  Result<Ok> use_scenario(std::unique_ptr<const Scenario> loaded, std::optional<Movement> movement);
  /// The game of `loaded` under `movement` (the current one where both are unchanged).
  Result<std::shared_ptr<PreparedGame>> game_of(const Scenario& loaded,
                                                std::optional<Movement> movement) const;
  Result<std::unique_ptr<MethodAdaptor>> make_current(const MethodEntry& entry,
                                                      const MethodParams& params) const;
  void install(const MethodEntry& entry, const MethodParams& params,
               std::unique_ptr<MethodAdaptor> method);
  Result<Ok> ready() const;
  void count_visit(const State& before, const State& after);
  /// The method of a new Session: the exact optimum.
  static const MethodEntry& initial_entry();

  std::unique_ptr<const Scenario> loaded_;
  std::string loaded_json_;  ///< the text loaded_ was read from
  std::optional<Movement> movement_;
  std::shared_ptr<PreparedGame> game_;  ///< loaded_ under movement_, with its exact optimum
  const MethodEntry* entry_ = &initial_entry();
  MethodParams params_;
  std::unique_ptr<MethodAdaptor> method_;
  uint64_t seed_ = 0;
  Rules shown_rules_;
  State state_;
  std::string halted_outcome_;  ///< how the method ended the shown game ("" if it did not)
  std::string halted_message_;
  Rng adversary_rng_;
  Rng method_rng_;
  std::vector<int64_t> visits_;
  std::vector<UnitOutcome> replications_;
};

}  // namespace casevac
