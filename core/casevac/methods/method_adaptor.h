// A method as every front end drives it: the adaptor interface behind the registry.
//
// Each method has one adaptor (session/<name>_method.cpp), a `MethodAdaptor` that gives
//   the interactive Session  its training (learners, epoch by epoch), the player of the shown
//                            game and its overlays (action values, adversary forecast, planned
//                            path, estimated transitions, the exact value of its policy);
//   every front end          its units: `run_unit(seed)` plays one trial, replication or game
//                            from that seed alone (const and thread-safe, so a table runs units
//                            on any number of threads), with hooks for the CLI's extras.
// The factory in the registry builds it from a MethodContext.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "casevac/game/profile.h"
#include "casevac/methods/unit.h"
#include "casevac/plan/mip.h"

namespace casevac {

/// What a method may be configured with; each method reads the fields its registry entry lists
/// (unset: the profile's own value).
struct MethodParams {
  Profile profile = Profile::kReference;
  std::optional<int> epochs;        ///< learners: training epochs (games) of a unit
  std::optional<int> observations;  ///< online: k, adversary moves watched before a game
  std::optional<double> phi;        ///< online: the importance of avoiding adversaries
  /// online: every unit shares one estimate, made from this seed's observations (a per-run
  /// table column); unset: each game estimates from its own seed.
  std::optional<uint64_t> estimate_seed;
  /// dqn: play every game, a win or a capture ending only its game (a learning curve).
  bool all_epochs = false;
};

/// How far a learner's unit is: its training epochs and environment steps so far.
struct UnitProgress {
  int epochs_done = 0;
  int epochs = 0;  ///< planned (a replication that stops at its first win plays fewer)
  int64_t steps = 0;
};

/// The CLI's extras, called while a unit runs (each optional).
struct UnitHooks {
  /// One JSON line of the unit's log: per epoch (learners) or per step (planners).
  std::function<void(std::string line)> trace;
  /// The trained network (save_mlp's JSON), once training is over (the DQN).
  std::function<void(std::string network_json)> network;
  /// Every model the planner builds before it solves it (step t, its n-th model of that step),
  /// with names (the online planner).
  std::function<void(int t, int model, const MipModel& mip)> model;
  /// After every training epoch (learners).
  std::function<void(const UnitProgress& progress)> progress;
  /// A clock in seconds that times the planner's whole decisions (the core reads none; without
  /// it a decision's time is GLPK's clock alone).
  std::function<double()> clock;

  /// No hooks but `clock`.
  static UnitHooks timed(std::function<double()> clock) {
    UnitHooks hooks;
    hooks.clock = std::move(clock);
    return hooks;
  }
};

/// The action values overlay: the UAV placed on every cell, the rest of the state as now.
struct ActionValues {
  std::vector<std::array<double, kActionCount>> values;  ///< per cell; NaN for illegal moves
  std::vector<int> greedy;  ///< per cell: the method's move there (an action id, 0-3)
};

/// A step of a planner's current plan: on `cell` at time `t`.
struct PlannedStep {
  int t = 0;
  Cell cell;
};

/// One adversary's estimated and true movement (online planner): row `from`, column `to` over its
/// territory cells.
struct TransitionView {
  std::vector<Cell> territory;  ///< the cells, in the rows' order
  std::vector<std::vector<double>> estimated;
  std::vector<std::vector<double>> truth;
  int observations = 0;  ///< moves watched so far
};

/// The method's next move in a shown game; without one the method ends the game, as its unit
/// would (e.g. the planner finds no plan: "infeasible").
struct MethodMove {
  std::optional<Action> action;
  std::string outcome;  ///< without an action: how the game ends
  std::string message;  ///< without an action: why
};

/// The exact model and optimum of a game, built on first use and shared; thread-safe.
class ExactOptimum {
 public:
  ExactOptimum(const Scenario& scenario, const Rules& rules, const ExactOptions& options = {})
      : scenario_(&scenario), rules_(rules), options_(options) {}
  /// The optimum of the same scenario under `rules`, within the same limits: where the rules are
  /// this one's, it shares this one's model and solution (built once, by whichever asks first),
  /// so the columns of a comparison and a session's methods solve each game once.
  std::unique_ptr<ExactOptimum> for_rules(const Rules& rules) const;
  /// The limits it builds and solves under (a method's own optima use its context's).
  const ExactOptions& options() const { return options_; }
  /// Builds and solves on first call; later calls return the first call's result.
  Result<Ok> ensure();
  /// The optimum, or none when the model is beyond the exact solver's limits.
  Result<std::optional<double>> expected_return();
  /// After a successful ensure().
  const ExactModel& model() const { return *solved_->model; }
  const ExactSolution& solution() const { return *solved_->solution; }

 private:
  struct Solved {  ///< what ensure() computes, shared by the optima for_rules hands out
    std::mutex mutex;
    std::optional<Error> error;
    std::unique_ptr<ExactModel> model;
    std::unique_ptr<ExactSolution> solution;
  };
  const Scenario* scenario_;
  Rules rules_;
  ExactOptions options_;
  std::shared_ptr<Solved> solved_ = std::make_shared<Solved>();
};

/// The game without a method's safety step cap: trials are scored and optima computed on it.
Rules uncapped(Rules rules);

/// A shown game (or a learner's one greedy game) without a step cap stops after 10 n^2 steps,
/// so a policy that cycles still ends.
Rules shown_game_rules(const Scenario& scenario, Rules rules);

class MethodAdaptor {
 public:
  virtual ~MethodAdaptor() = default;
  /// The rules of the method's games (training, shown games and units).
  virtual const Rules& rules() const = 0;
  /// Every setting of the method, as a JSON object (echoed into outputs so a run can be repeated).
  virtual std::string config_json() const { return "{}"; }

  /// One unit with unit seed `seed`, independent of the training and games so far.
  virtual Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& hooks) const = 0;
  /// The exact optimum of the game units are scored against: none when it is too large (the
  /// optimum method, which has no games without it, fails with the limit instead).
  virtual Result<std::optional<double>> unit_optimum() const = 0;

  /// Learners: the epochs of a trial and those done (planners: 0 and 0).
  virtual int epochs() const { return 0; }
  virtual int epochs_done() const { return 0; }
  /// Plays the next training epoch (only while epochs_done() < epochs()).
  virtual TrainingEpisode train_epoch(const StepObserver& on_step);
  /// Builds what the player needs (e.g. the optimum's solve); called before the method moves.
  virtual Result<Ok> prepare() { return Ok{}; }
  /// The player of shown games (after prepare()); nullptr when the user chooses every move.
  virtual Method* player() = 0;
  /// The player's next move in a shown game (after prepare()).
  virtual MethodMove next_move(const State& state, Rng& method_rng);
  /// A shown game starts (planners forget per-game state).
  virtual void new_game() {}
  /// The action values around `state` (nullopt: the method has none).
  virtual Result<std::optional<ActionValues>> action_values(const State& state);
  /// The adversary cloud after 1..steps moves from `state` (as forecast_risk): the true
  /// model by default, the planner's estimate for the online planner.
  virtual std::vector<double> forecast(const State& state, int steps) const;
  /// The plan behind the last move (planners with a plan).
  virtual std::vector<PlannedStep> planned_path() const { return {}; }
  /// The estimated movement of each adversary (the online planner).
  virtual std::vector<TransitionView> transitions() const { return {}; }
  /// The exact value of the policy shown games play (nullopt: not a stationary policy).
  virtual Result<std::optional<PolicyEvaluation>> evaluation() {
    return std::optional<PolicyEvaluation>();
  }
  /// The method's network as save_mlp's JSON (the DQN; others: an error).
  virtual Result<std::string> network_json() const;
  /// Plays a saved network (load_mlp's JSON) from now on, training over (the DQN; others: an
  /// error). On error nothing changes.
  virtual Result<Ok> load_network(std::string_view json);

 protected:
  explicit MethodAdaptor(const Scenario& scenario) : scenario_(&scenario) {}
  const Scenario& scenario() const { return *scenario_; }

 private:
  const Scenario* scenario_;
};

/// What a factory gets: the scenario (it outlives the method), the parameters, the trial's seed
/// (training and the shown game) and the scenario's exact optimum under default rules.
struct MethodContext {
  const Scenario& scenario;
  const MethodParams& params;
  uint64_t seed;
  ExactOptimum& optimum;
};

using MethodFactory = Result<std::unique_ptr<MethodAdaptor>> (*)(const MethodContext& context);

/// The UAV of `state` moved to every cell in turn: values[a] from `value_of(placed, a)` for
/// legal moves, NaN otherwise; greedy from `choose(placed)`.
template <class ValueOf, class Choose>
ActionValues action_values_around(const Scenario& scenario, const State& state, ValueOf value_of,
                                  Choose choose) {
  const int cells = scenario.grid().cell_count();
  ActionValues out;
  out.values.resize(cells);
  out.greedy.resize(cells);
  for (int cell = 0; cell < cells; ++cell) {
    State placed = state;
    placed.agent = static_cast<int16_t>(cell);
    for (Action a : kActions) {
      const bool legal = has_action(scenario.legal_actions(cell), a);
      out.values[cell][static_cast<int>(a)] =
          legal ? value_of(placed, a) : std::numeric_limits<double>::quiet_NaN();
    }
    out.greedy[cell] = static_cast<int>(choose(placed));
  }
  return out;
}

}  // namespace casevac
