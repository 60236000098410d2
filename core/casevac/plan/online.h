// Online optimization: the planner of the paper's "Online Optimization Method" (spec section 5).
//
// Before a game the UAV watches the adversaries for k steps and estimates their transition
// matrices by counting moves (5.2). At every step it forecasts the risk p_i^t (the chance of
// meeting an adversary on cell i at time t) from each adversary's current cell, builds a
// time-expanded binary program of its route from the current state, solves it with GLPK, plays
// the first move of the plan, and observes. Time-expanded network, one layer per time step:
//
//   t0      t0+1     t0+2          x_ij^t = 1: move i -> j during step t (arriving at t+1)
//   cur --> (j) ---> (k) ---> ...  y_i^t  = 1: on node i at time t
//
// Two formulations, chosen by the profile:
//   kLegByLeg   (reference, 5.4, the authors' code): plan only to the next target, i.e. the first
//               uncollected reward in the scenario's order, then the exits; absolute horizon T that
//               shrinks every step; node cost (t - 1) - r_i + phi * p_i^t with r = 100.
//   kWholeRoute (paper, (1a)-(1h) as printed): one route from the current cell to an exit, each
//               uncollected reward a bonus r = 200 in the objective, node cost t - r_i + phi *
//               p_i^t, a horizon relative to t0. The printed model needs three readings to describe
//               a walk at all, documented in online_model.cpp: the agent starts on its current
//               cell, (1d) pairs presence at t with departure at t (as printed, x^{t+1}, which
//               would make every move take two time units against (1e)), and nothing leaves an exit
//               ("they no longer need to move") except the current cell at t0.
// Both are minimum-cost simple walks with one move per time step (no waiting, no revisits).
//
// Model size: with `prune` the builder leaves out every x and y that no feasible walk can use
// (node i at time t needs distance(current, i) <= t - t0 of the right parity and
// distance(i, destination) <= T - t), and with `prune_by_bound` also every x and y that no
// optimal plan can use (a (node, time) relaxation bound against a known plan). Neither changes
// the optimum (tests compare with the unpruned model); the one exception is a defect of 5.4's
// model, free arcs out of the current cell, documented in online_model.cpp.
//
// Ties between equal-cost plans go wherever GLPK's branch-and-bound lands (deterministic for the
// same model, which is built in a fixed order); Gurobi's choices are not reproducible (O13).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/game.h"
#include "casevac/game/method.h"
#include "casevac/plan/mip.h"
#include "casevac/game/profile.h"

namespace casevac {

// ---------------------------------------------------------------------------------------------
// Transition matrices, estimation and the risk forecast

/// Weights of one adversary's moves between its territory positions (Patrol::position order),
/// row-major; as a matrix, row `from` holds the probabilities of the next position.
struct TransitionMatrix {
  int size = 0;
  std::vector<double> weights;  ///< size * size
  double at(int from, int to) const { return weights[from * size + to]; }
  double& at(int from, int to) { return weights[from * size + to]; }
};

/// A size x size matrix of zeros.
TransitionMatrix zero_transitions(int size);

/// The patrol's true movement as a matrix (from adversary_moves, the game's own model).
TransitionMatrix exact_transitions(const Patrol& patrol);

/// Rows divided by their sums; a row never observed stays all zero (5.2: no smoothing).
TransitionMatrix normalised(const TransitionMatrix& counts);

/// The distribution over territory positions after 1..steps moves from `position` under
/// `matrix` (the row of matrix^s): entry [(s - 1) * size + p]. The one propagation routine of
/// the forecast, for true and estimated matrices alike.
std::vector<double> propagate(const TransitionMatrix& matrix, int position, int steps);

/// Which adversaries the UAV watches before the game.
enum class ObservedAdversaries : uint8_t {
  kFirstForAll,  ///< adversary 0 only; its counts are applied to every adversary (5.2, 9x9)
  kEach,         ///< every adversary, k steps each
};

/// What the UAV knows of the adversaries' movement: per adversary, counts of observed moves
/// between its territory positions.
struct TransitionEstimate {
  std::vector<TransitionMatrix> counts;  ///< one per adversary
  int observations = 0;                  ///< steps watched per observed adversary

  /// Adversary k's estimated matrix (normalised counts).
  TransitionMatrix matrix(int adversary) const { return normalised(counts[adversary]); }
  /// Counts one observed move of adversary k between two cells of its territory.
  void observe(const Scenario& scenario, int adversary, int from_cell, int to_cell);
};

/// Watches the adversaries for `observations` steps each from their start cells, moving by their
/// true movement (one uniform01 per step from stream "observation" of `seed`), and counts.
/// kFirstForAll maps adversary 0's counts onto adversary k by offset from the start cells; it
/// fails when a territory is not a translate of adversary 0's.
Result<TransitionEstimate> estimate_transitions(const Scenario& scenario, int observations,
                                                ObservedAdversaries observed, uint64_t seed);

/// The true model as an estimate: each adversary's exact matrix (the "true matrix" runs, 5.6).
TransitionEstimate exact_estimate(const Scenario& scenario);

/// Risk on the grid for the `steps` times after now: entry [(s - 1) * cells + cell] is the
/// expected number of adversaries on `cell` after s moves from `now` under the estimate (the
/// probability when territories are disjoint, as in the paper's games).
std::vector<double> forecast_risk(const Scenario& scenario, const TransitionEstimate& estimate,
                                  const AdversaryCells& now, int steps);

// ---------------------------------------------------------------------------------------------
// Configuration (profiles)

enum class OnlineFormulation : uint8_t {
  kLegByLeg,    ///< 5.4: the next target only, in the fixed order (O2)
  kWholeRoute,  ///< (1a)-(1h): one route to an exit, rewards as bonuses (5.5)
};

enum class HorizonRule : uint8_t {
  kAbsolute,  ///< plans end at the absolute time `horizon` (O4: the code's T, shrinking)
  kRelative,  ///< plans end `horizon` steps after the shortest route that collects every
              ///< remaining reward and exits (Manhattan lengths), counted from t0
};

struct OnlineConfig {
  OnlineFormulation formulation = OnlineFormulation::kLegByLeg;  ///< O2 / 5.5.1
  double phi = 100000;  ///< importance of avoiding adversaries (5.4 `importance`; paper: unset)
  /// r_i of an uncollected reward in the objective (O3: 100); nullopt: the reward's own value.
  std::optional<int> planning_reward = 100;
  /// Node cost counts time as (t - time_offset): the code's (t - 1) = 1 (5.5.3), the paper's t = 0.
  int time_offset = 1;
  HorizonRule horizon_rule = HorizonRule::kAbsolute;  ///< O4
  int horizon = 25;      ///< T (absolute) or the slack beyond the shortest route (relative)
  int observations = 8;  ///< k, steps watched before the game (5.2; Tables 3, 7: 8)
  ObservedAdversaries observed = ObservedAdversaries::kFirstForAll;  ///< O5
  bool refresh_estimate = false;  ///< O6: count every adversary move seen during play
  EarlyExit early_exit = EarlyExit::kEndAsSuccess;  ///< O10: entering the exit ends the game
  std::optional<int> step_cap;                      ///< games are truncated after this many steps
  bool prune = true;  ///< leave out the x and y no feasible walk can use
  /// With pruning: also leave out every x and y through which even the (node, time) relaxation
  /// costs more than the optimum could: first solve for plans at the relaxation's own bound
  /// (usually the optimum), else against the best plan found. The optimum is unchanged.
  bool prune_by_bound = true;
  /// Most-fractional branching: about 3x faster than GLPK's default on these models (the
  /// relaxation is usually tight but fractional), with the same optimum.
  SolveOptions solve = [] {
    SolveOptions options;
    options.branching = Branching::kMostFractional;
    return options;
  }();
};

/// The authors' code (5.2-5.4): T = n^2 (n^2 + 10 = 91 in the 9x9 random notebook, i.e. with
/// random adversaries and more than one of them), phi = 1e5, r = 100, adversary 0 watched.
OnlineConfig reference_online_config(const Scenario& scenario);

/// (1a)-(1h) as printed: whole route, r = each reward's value, time term t, every adversary
/// watched and the estimate refreshed during play ("the most up-to-date transition
/// probabilities"), horizon = shortest route + 2n, an early exit ends the game as a loss ("they
/// have effectively exited the grid"), step cap 4 n^2 as a safety net.
OnlineConfig paper_online_config(const Scenario& scenario);

/// The config of `profile`.
OnlineConfig online_config(Profile profile, const Scenario& scenario);

/// Checks the config's fields (errors name the field).
Result<Ok> check_online_config(const OnlineConfig& config);

/// The game rules a config plays under: the scenario's, with its early-exit rule and step cap.
Rules online_rules(const Scenario& scenario, const OnlineConfig& config);

// ---------------------------------------------------------------------------------------------
// The model of one step

/// One planning problem and how to read its first move.
struct OnlineModel {
  MipModel mip;
  int t0 = 0;
  int horizon_end = 0;            ///< the last time of the plan (T)
  int latest_arrival = 0;         ///< walks reach a destination by then (T, or less: max_detour)
  int shortest_walk = 0;          ///< fewest moves to a destination (Manhattan)
  std::vector<int> destinations;  ///< the cells a plan must reach (a reward, or the exits)
  std::array<int, kActionCount> first_move{-1, -1, -1, -1};  ///< column of x_{cur,j}^{t0}
  /// x_{from,to}^t is column `column`, for every arc column of the model.
  struct ArcColumn {
    int column;
    int t;
    int from;
    int to;
  };
  std::vector<ArcColumn> arcs;
  /// With pruning: no solution has a lower objective (the (node, time) relaxation, which lets
  /// walks revisit cells; +infinity when no walk reaches a destination in time).
  double relaxation_bound = kInfinity;
  /// The relaxation's cheapest walk is simple, hence a plan, and relaxation_bound the optimum.
  bool relaxed_walk_is_plan = false;
  /// The objective the columns were pruned against (nullopt: none).
  std::optional<double> bound;
};

struct ModelOptions {
  bool with_names = false;  ///< name columns and rows (for write_cplex_lp)
  /// With pruning: also leave out walks longer than the shortest by more than this many moves
  /// (nullopt: walks may use the whole horizon).
  std::optional<int> max_detour;
  /// With pruning: leave out every x and y through which even the relaxation costs more than
  /// this objective, a known plan's (the optimal plans survive).
  std::optional<double> bound;
  /// With pruning: bound by the relaxation's own optimum instead (or as well). The model then
  /// holds a plan only if some plan reaches that lower bound, and such a plan is optimal.
  bool bound_by_relaxation = false;
};

/// The time-expanded MIP for the ongoing `state`.
OnlineModel build_online_model(const Scenario& scenario, const OnlineConfig& config,
                               const TransitionEstimate& estimate, const State& state,
                               const ModelOptions& options = {});

// ---------------------------------------------------------------------------------------------
// The planner and one replication

/// Statistics of one step's solves (status, size and objective of the last model solved).
struct PlanStats {
  SolveStatus status = SolveStatus::kError;
  int rows = 0;  ///< after pruning
  int columns = 0;
  int64_t nonzeros = 0;
  int64_t nodes = 0;   ///< branch-and-bound nodes, summed over the step's solves
  double seconds = 0;  ///< GLPK's clock, summed over the step's solves
  double objective = 0;
  int solves = 0;          ///< models solved for the step (the horizon cut may take two)
  int latest_arrival = 0;  ///< of the last model
};

struct Plan {
  std::optional<Action> action;  ///< the first move; none when the solve found no plan
  /// The solved walk: (t, cell) from (t0, the current cell) along the plan's moves.
  std::vector<std::pair<int, int>> path;
  PlanStats stats;
  std::string message;  ///< why there is no action
};

/// Called with every model the planner builds, before it is solved.
using ModelObserver = std::function<void(const State&, const OnlineModel&)>;

/// The online planner as a Method. It owns a copy of the estimate (refreshed during play when
/// the config says so); use one planner per game.
class OnlinePlanner final : public Method {
 public:
  /// `scenario` must outlive the planner; the config must pass check_online_config.
  OnlinePlanner(const Scenario& scenario, OnlineConfig config, TransitionEstimate estimate);

  /// Builds and solves the model of `state` and reads its first move.
  Plan plan(const State& state);
  /// plan(state)'s move; without one, the lowest legal action (the front ends do not play it:
  /// they end the game with no_plan_outcome, as run_online_replication does).
  Action act(const State& state, Rng& rng) override;
  /// Counts the adversaries' moves when the config refreshes the estimate.
  void observe(const State& before, Action action, const StepResult& result) override;

  const Plan& last_plan() const { return last_plan_; }
  const TransitionEstimate& estimate() const { return estimate_; }
  const OnlineConfig& config() const { return config_; }
  /// Called with every model built, before it is solved (e.g. to write it as CPLEX LP, for
  /// which `with_names` names the columns and rows).
  void set_model_observer(ModelObserver observer, bool with_names = true) {
    model_observer_ = std::move(observer);
    model_observer_names_ = with_names;
  }

 private:
  SolveResult solve_model(const State& state, const OnlineModel& model, const SolveOptions& options,
                          PlanStats& stats);

  const Scenario* scenario_;
  OnlineConfig config_;
  TransitionEstimate estimate_;
  Plan last_plan_;
  ModelObserver model_observer_;
  bool model_observer_names_ = false;
};

enum class ReplicationOutcome : uint8_t {
  kSuccess,  ///< exited (with every reward, or early under O10)
  kCaptured,
  kFailed,       ///< exited early under a rule that makes that a loss
  kTruncated,    ///< the step cap cut the game off
  kInfeasible,   ///< a step's model had no solution (the authors' code would crash, O4)
  kSolverError,  ///< GLPK failed, or stopped without a plan
};

/// "success", "captured", "failed", "truncated", "infeasible" or "solver_error".
std::string_view replication_outcome_name(ReplicationOutcome outcome);

/// How a game ends when the planner has no move (`plan.action` is empty): kInfeasible when the
/// step's model has no solution, else kSolverError.
ReplicationOutcome no_plan_outcome(const Plan& plan);

struct Replication {
  ReplicationOutcome outcome = ReplicationOutcome::kSolverError;
  int total_reward = 0;  ///< the game's score: the bookkeeping of 5.3 under online_rules
  int steps = 0;
  std::vector<Action> moves;
  std::vector<PlanStats> solves;  ///< one per planned step (the last one failed, if any did)
  State final_state;
  std::string message;  ///< the planner's, when it found no plan
};

/// Plays one game with the planner. `estimate` is the shared estimate of a run (5.2: the authors
/// share one per run); nullopt estimates from this seed's "observation" stream with
/// config.observations and config.observed. The adversaries draw from stream "adversary".
/// `observer`, when set, sees every model (with names, e.g. to write it as CPLEX LP).
Result<Replication> run_online_replication(const Scenario& scenario, const OnlineConfig& config,
                                           const std::optional<TransitionEstimate>& estimate,
                                           uint64_t seed, const ModelObserver& observer = {});

}  // namespace casevac
