// An interactive game for the web page: one scenario, one method, one seed, played step by step.
// The page drives one Session per view through thin embind bindings; the tests drive it natively.
//
// Methods plug in by name through one registry (`method_registry`). Each entry's factory makes a
// `SessionMethod`: the adapter that gives the Session a method's training (learners), the player
// of the shown game, its overlays (action values, adversary forecast, planned path, estimated
// transitions) and its replications. An entry without a factory is listed as "not in this build".
//
// Randomness follows `casevac run` for the same method and seed, so the command line the page
// shows reproduces the page's run:
//   training (learners)  the method's own streams of the seed (tabular: "adversary" and
//                        "exploration", as run_tabular_trial; DQN: as run_dqn_replication);
//   the shown game       streams "adversary" and "method" of the seed, fresh at every new game
//                        (the game `casevac run --method optimum` plays): every method shown with
//                        one seed faces the same adversary draws (side-by-side mode);
//   replication i        its own unit seed derive_seed(seed, "replication/i"), whose
//                        `casevac run --seed` is that replication.
// A shown game is truncated after 10 n^2 steps when its rules have no step cap, so a learned
// policy that cycles still ends (replications follow the CLI exactly).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/exact.h"
#include "casevac/game/method.h"
#include "casevac/game/profile.h"
#include "casevac/learn/tabular.h"

namespace casevac {

/// What a method may be configured with (each method reads the fields it uses).
struct MethodParams {
  Profile profile = Profile::kReference;
  int epochs = 1000;     ///< learners: training epochs of a trial
  int observations = 8;  ///< online: k, adversary moves watched before a game
  double phi = 100000;   ///< online: the importance of avoiding adversaries
};

/// A learner's training epoch, as every learner reports it.
using TrainingEpisode = TabularEpisode;

/// The action values overlay: the UAV placed on every cell, the rest of the state as now.
struct ActionValues {
  std::vector<std::array<double, kActionCount>> values;  ///< per cell; NaN for illegal moves
  std::vector<Action> greedy;                            ///< per cell: the method's move there
};

/// A step of a planner's current plan: on `cell` at time `t`.
struct PlannedStep {
  int t = 0;
  int cell = 0;
};

/// One adversary's estimated and true movement (online planner): row `from`, column `to` over its
/// territory cells, row-major.
struct TransitionView {
  std::vector<int> territory;  ///< the cells, in the rows' order
  std::vector<double> estimated;
  std::vector<double> truth;
  int observations = 0;  ///< moves watched so far
};

/// One replication: a tabular trial (its greedy policy scored exactly), a DQN replication (as
/// Tables 2 and 6 count it) or a planner's game.
struct ReplicationUnit {
  uint64_t seed = 0;  ///< `casevac run --seed` of this unit
  bool success = false;
  /// The game's score (planners), the greedy policy's expected return (tabular; NaN when the
  /// policy may run forever) or the best game's return (DQN).
  double reward = 0;
  double optimum = 0;  ///< exact optimum of the game the unit was played under
  int64_t steps = 0;   ///< environment steps (a trial: over all epochs)
  std::string outcome;  ///< "success", "captured", ... (a trial: "success" or "failure")
};

/// The replications so far: reward and regret average the successful ones (spec 5.6).
struct ReplicationSummary {
  int replications = 0;
  int successes = 0;
  double mean_reward = 0;  ///< NaN without a success
  double mean_regret = 0;  ///< optimum - reward, NaN without a success
};

/// Successes, mean reward and regret of `units`.
ReplicationSummary summarize_replications(std::span<const ReplicationUnit> units);

/// The exact model and optimum of a game, built on first use and shared (the Session shows it;
/// the optimum method plays it).
class ExactOptimum {
 public:
  ExactOptimum(const Scenario& scenario, const Rules& rules) : scenario_(&scenario), rules_(rules) {}
  /// Builds and solves on first call; later calls return the same objects.
  Result<Ok> ensure();
  /// After a successful ensure().
  const ExactModel& model() const { return *model_; }
  const ExactSolution& solution() const { return *solution_; }

 private:
  const Scenario* scenario_;
  Rules rules_;
  std::unique_ptr<ExactModel> model_;
  std::unique_ptr<ExactSolution> solution_;
};

/// A method as the Session drives it. Overlays a method does not have return empty values.
class SessionMethod {
 public:
  virtual ~SessionMethod() = default;
  /// The rules of the method's games (training, shown games and replications).
  virtual const Rules& rules() const = 0;
  /// Learners: the epochs of a trial and those done (planners: 0 and 0).
  virtual int epochs() const { return 0; }
  virtual int epochs_done() const { return 0; }
  /// Plays the next training epoch (only while epochs_done() < epochs()).
  virtual TrainingEpisode train_epoch(const StepObserver& on_step);
  /// Builds what the player needs (e.g. the optimum's solve); called before the method moves.
  virtual Result<Ok> prepare() { return Ok{}; }
  /// The player of shown games (after prepare()); nullptr when the user chooses every move.
  virtual Method* player() = 0;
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
  /// One replication with unit seed `seed`, independent of the training so far.
  virtual Result<ReplicationUnit> replicate(uint64_t seed) = 0;
  /// The method's network as save_mlp's JSON (the DQN; others: an error).
  virtual Result<std::string> network_json() const;
  /// Plays a saved network (load_mlp's JSON) from now on, training over (the DQN; others: an
  /// error). On error nothing changes.
  virtual Result<Ok> load_network(std::string_view json);

 protected:
  explicit SessionMethod(const Scenario& scenario) : scenario_(&scenario) {}
  const Scenario& scenario() const { return *scenario_; }

 private:
  const Scenario* scenario_;
};

/// What a factory gets: the scenario (it outlives the method), the parameters, the trial's seed
/// and the scenario's exact optimum under default rules (built on first use).
struct MethodContext {
  const Scenario& scenario;
  const MethodParams& params;
  uint64_t seed;
  ExactOptimum& optimum;
};

using MethodFactory = Result<std::unique_ptr<SessionMethod>> (*)(const MethodContext& context);

/// A registry entry: a method by the name `casevac run --method` knows it.
struct MethodEntry {
  std::string_view name;   ///< "tabular", "dqn", "online", "optimum", "manual"
  std::string_view label;  ///< for menus
  bool learns = false;     ///< has a training phase (epochs)
  bool uses_profile = false;
  bool uses_observations = false;  ///< k and phi (the online planner)
  bool has_cli = true;             ///< `casevac run --method NAME` exists
  MethodFactory create = nullptr;  ///< nullptr: not in this build
};

/// Every method the page lists, available or not, in menu order.
std::span<const MethodEntry> method_registry();

/// The entry named `name`, or nullptr.
const MethodEntry* find_method(std::string_view name);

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

  /// Replaces the scenario (validated by the same code as the CLI), keeping the method, its
  /// parameters, the adversary override and the seed, and starts a new trial. On error nothing
  /// changes.
  Result<Ok> load(std::string_view scenario_json);
  bool loaded() const { return scenario_ != nullptr; }
  /// The scenario played: the loaded one with the adversary override applied.
  const Scenario& scenario() const { return *scenario_; }
  /// The loaded scenario as given.
  const Scenario& loaded_scenario() const { return *loaded_; }

  /// Every adversary moves by `movement` (nullopt: each by its own); a new trial starts. Errors
  /// as with_movement (e.g. clockwise on a territory that is not a loop); nothing changes then.
  Result<Ok> set_adversary(std::optional<Movement> movement);
  std::optional<Movement> adversary_override() const { return movement_; }

  /// Chooses the method by registry name and starts a new trial. Errors: unknown name, not in
  /// this build, bad parameters; the previous method stays then.
  Result<Ok> set_method(std::string_view name, const MethodParams& params);
  const MethodEntry& method() const { return *entry_; }
  const MethodParams& params() const { return params_; }

  /// A new trial with `seed`: the method starts afresh (untrained) and so does the shown game.
  Result<Ok> reset(uint64_t seed);
  uint64_t seed() const { return seed_; }

  /// The shown game restarts from the initial state (training kept).
  void new_game();
  const State& state() const { return state_; }
  /// The rules of the shown game (the method's, with the display step cap).
  const Rules& rules() const { return shown_rules_; }

  int epochs() const { return method_ ? method_->epochs() : 0; }
  int epochs_done() const { return method_ ? method_->epochs_done() : 0; }
  /// Runs up to `max_epochs` more training epochs. Errors: no scenario, not a learner.
  Result<std::vector<TrainingEpisode>> train(int max_epochs);

  /// Plays `action` (the user's move, under any method) or, for nullopt, the method's move.
  /// Errors: no scenario, game over, illegal move, a manual game without a move.
  Result<StepResult> step(std::optional<Action> action);

  /// The exact optimum of the scenario under the default rules (computed on first use).
  Result<OptimumSummary> optimum();

  // Overlays of the current state (empty when the method has none).
  Result<std::optional<ActionValues>> action_values();
  /// forecast_risk-shaped: after 1..steps moves from now.
  std::vector<double> forecast(int steps) const;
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
  Result<Ok> load_network(std::string_view json);

  /// The unit seed of replication `index`: derive_seed(seed(), "replication/<index>").
  uint64_t replication_seed(int index) const;
  /// Runs the next replication of the current setting (independent of the shown trial) and
  /// keeps it; a new trial, method or scenario clears them.
  Result<ReplicationUnit> replicate_next();
  const std::vector<ReplicationUnit>& replications() const { return replications_; }
  ReplicationSummary replication_summary() const { return summarize_replications(replications_); }

 private:
  Result<Ok> use_scenario(std::unique_ptr<const Scenario> loaded, std::optional<Movement> movement);
  Result<std::unique_ptr<SessionMethod>> make_method(const MethodEntry& entry,
                                                     const MethodParams& params) const;
  void install(const MethodEntry& entry, const MethodParams& params,
               std::unique_ptr<SessionMethod> method);
  Result<Ok> ready() const;

  std::unique_ptr<const Scenario> loaded_;
  std::unique_ptr<const Scenario> scenario_;
  std::optional<Movement> movement_;
  std::unique_ptr<ExactOptimum> optimum_;
  const MethodEntry* entry_ = find_method("optimum");
  MethodParams params_;
  std::unique_ptr<SessionMethod> method_;
  uint64_t seed_ = 0;
  Rules shown_rules_;
  State state_;
  Rng adversary_rng_;
  Rng method_rng_;
  std::vector<int64_t> visits_;
  std::vector<ReplicationUnit> replications_;
};

}  // namespace casevac
