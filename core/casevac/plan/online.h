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
// Three formulations, chosen by the profile:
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
//   kExpectedReturn (improved): one route to an exit that collects every remaining reward on the
//               way, revisits allowed (waiting by stepping back and forth is a move like any
//               other), as a shortest path over (time, cell, collected rewards): x_{(i,m)(j,m')}^t
//               moves from cell i with rewards m to j with m' during step t. Each move costs what
//               the game pays for it (minus the step reward, a reward's value on its first entry,
//               the exit's on the last) plus phi * p_j^{t+1}; with phi = step - capture (999 in
//               the paper's scheme) the objective is minus the plan's expected return under the
//               forecast, a meeting counted as a capture's cost in place of the step's (exact when
//               the plan meets no adversary, first order in the meeting probabilities otherwise).
// kLegByLeg and kWholeRoute are minimum-cost simple walks with one move per time step (no
// waiting, no revisits); kExpectedReturn is a minimum-cost walk.
//
// Every model is also solved by a dynamic program over (time, cell, came, collected rewards)
// (online_walks.h): exact for kExpectedReturn; for the simple-walk formulations a relaxation (it
// forbids only turning straight back) followed by a search for the cheapest simple walk within its
// bound. The DP's plan is GLPK's first incumbent, and every column through which even the DP pays
// more than that plan is left out of the model (`prune_by_bound`); when the DP has proven the plan
// optimal GLPK stops at it (objective_target), else GLPK's branch-and-bound proves or improves it.
// Tests check GLPK's optimum against the DP's on models built without its help.
//
// Model size: with `prune` the builder leaves out every x and y that no feasible walk can use
// (node i at time t needs distance(current, i) <= t - t0 of the right parity and
// distance(i, destination) <= T - t; kExpectedReturn: every (time, cell, rewards) state that no
// walk from the current state to an exit with every reward passes). Pruning does not change the
// optimum (tests compare with the unpruned model); the one exception is a defect of 5.4's model,
// free arcs out of the current cell, documented in online_model.cpp.
//
// Ties between equal-cost plans go to the DP's plan when GLPK stops at it, else wherever GLPK's
// branch-and-bound lands (deterministic for the same model, which is built in a fixed order);
// Gurobi's choices are not reproducible (O13).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "casevac/game/game.h"
#include "casevac/game/method.h"
#include "casevac/game/profile.h"
#include "casevac/plan/mip.h"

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

/// Rows divided by their sums; a row never observed stays all zero (5.2: no smoothing, unless
/// the counts hold a prior's pseudo-counts).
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

/// The movements the improved estimate weighs for an adversary: the game's three and, for a
/// patrol that follows none of them, the counts' own matrix.
enum class Hypothesis : uint8_t {
  kClockwise,         ///< the loop's next cell, always (loop territories only)
  kCounterclockwise,  ///< the loop's previous cell, always (loop territories only)
  kUniform,           ///< a uniform choice among the territory neighbours: the game's random
  kCounted,           ///< the counts' matrix, the Dirichlet prior's posterior mean
};
inline constexpr int kHypothesisCount = 4;
/// One adversary's posterior probability of each Hypothesis.
using Beliefs = std::array<double, kHypothesisCount>;

/// Adversary's matrix under hypothesis h (its counts for kCounted).
TransitionMatrix hypothesis_matrix(const Patrol& patrol, const TransitionMatrix& counts,
                                   Hypothesis h);

/// What the UAV knows of the adversaries' movement: per adversary, counts of observed moves
/// between its territory positions, plus a Dirichlet prior's pseudo-counts when it has one; and,
/// when it weighs the movements (the improved profile), its belief in each Hypothesis: Bayes'
/// rule over the moves seen, from equal odds among those its territory allows, each move's
/// probability under kCounted being the counts' prediction before it. Eight clockwise moves on
/// an 8-cell ring leave 2^-8 / (1 + 2^-8 + 2^-8) = 0.4% on each random hypothesis, where
/// Laplace's counts alone give the counterclockwise move 1/3 in every cell.
struct TransitionEstimate {
  std::vector<TransitionMatrix> counts;  ///< one per adversary, pseudo-counts included
  int observations = 0;                  ///< steps watched per observed adversary
  /// The pseudo-count the counts started with on every move a territory allows (0: none, 5.2).
  double prior = 0;
  /// Per adversary, when the movements are weighed; empty: the counts alone (5.2).
  std::vector<Beliefs> beliefs;

  /// Adversary k's estimated one-step matrix: normalised counts, i.e. the posterior mean under
  /// the Dirichlet prior (the raw frequencies without one); with beliefs, their mixture of the
  /// hypotheses' matrices.
  TransitionMatrix matrix(const Scenario& scenario, int adversary) const;
  /// Counts one observed move of adversary k between two cells of its territory (and weighs it
  /// against each hypothesis first).
  void observe(const Scenario& scenario, int adversary, int from_cell, int to_cell);
  /// The moves of adversary k counted so far (its counts without the prior's pseudo-counts).
  int observed_moves(const Scenario& scenario, int adversary) const;
};

/// Watches the adversaries for `observations` steps each from their start cells, moving by their
/// true movement (one uniform01 per step from stream "observation" of `seed`), and counts, on
/// top of `prior` pseudo-counts on every move each territory allows (a symmetric Dirichlet prior
/// per territory cell: 1 is Laplace's rule of succession), weighing the movements when
/// `weigh_movements`. kFirstForAll maps adversary 0's counts onto adversary k by offset from the
/// start cells; it fails when a territory is not a translate of adversary 0's.
Result<TransitionEstimate> estimate_transitions(const Scenario& scenario, int observations,
                                                ObservedAdversaries observed, uint64_t seed,
                                                double prior = 0, bool weigh_movements = false);

/// The true model as an estimate: each adversary's exact matrix (the "true matrix" runs, 5.6).
TransitionEstimate exact_estimate(const Scenario& scenario);

/// The risk forecast of one planning step: the expected number of adversaries on each cell
/// after 1..steps moves from `now` under the estimate (the probability when territories are
/// disjoint, as in the paper's games), kept per territory: a 64x64 grid's 300-step forecast
/// would otherwise be 1.2 million numbers, nearly all of them 0.
class RiskForecast {
 public:
  RiskForecast(const Scenario& scenario, const TransitionEstimate& estimate,
               const AdversaryCells& now, int steps);
  int steps() const { return steps_; }
  /// Expected adversaries on `cell` after s moves, 1 <= s <= steps().
  double at(int cell, int s) const {
    double risk = 0.0;
    for (int i = first_[cell]; i < first_[cell + 1]; ++i) {
      const Cover& c = covers_[i];
      risk +=
          where_[c.adversary][static_cast<std::size_t>(s - 1) * sizes_[c.adversary] + c.position];
    }
    return risk;
  }

 private:
  struct Cover {  // a territory holding a cell
    int adversary;
    int position;
  };
  int steps_ = 0;
  std::vector<std::vector<double>> where_;  // per adversary: [(s - 1) * size + position]
  std::vector<int> sizes_;                  // per adversary: its territory's size
  std::vector<int> first_;  // per cell: its covers, first_[cell] .. first_[cell + 1]
  std::vector<Cover> covers_;
};

/// Risk on the grid for the `steps` times after now, every cell: entry [(s - 1) * cells + cell]
/// is RiskForecast::at(cell, s).
std::vector<double> forecast_risk(const Scenario& scenario, const TransitionEstimate& estimate,
                                  const AdversaryCells& now, int steps);

// ---------------------------------------------------------------------------------------------
// Configuration (profiles)

enum class OnlineFormulation : uint8_t {
  kLegByLeg,        ///< 5.4: the next target only, in the fixed order (O2)
  kWholeRoute,      ///< (1a)-(1h): one route to an exit, rewards as bonuses (5.5)
  kExpectedReturn,  ///< improved: one route to an exit through every reward, revisits allowed,
                    ///< each move priced as the game pays it (the plan's expected return)
};

/// The scalable layer of the improved planner: the order of the remaining casualties, then a DP
/// over (time, cell, stage) along it (ordered_walks.h).
struct OrderedLayer {
  bool ordered_only = false;  ///< plan every step in this layer, even where the exact one fits
  /// The moves a plan may spend beyond the route's length on waits and detours, at most (the
  /// exact layer's slack is the horizon, 2n): 24 are three laps of a patrol's 8-cell ring, and
  /// the states grow with its square.
  int slack = 24;
  /// The most states a step plans over; past them only the first stages of the route are
  /// planned in time, the rest counted at its length (a receding horizon).
  int64_t states = 400'000;
};

enum class HorizonRule : uint8_t {
  kAbsolute,  ///< plans end at the absolute time `horizon` (O4: the code's T, shrinking)
  kRelative,  ///< plans end `horizon` steps after the shortest route that collects every
              ///< remaining reward and exits (Manhattan lengths), counted from t0
};

/// GLPK's branch-and-bound nodes per step at most. A few steps of the simple-walk formulations
/// have a fractional relaxation whose bound only a long branching meets (paper-9x9 random, k = 25:
/// up to 1,367 nodes and 114 s for one step); past the limit the step's plan is GLPK's incumbent,
/// unproven, and its status kNodeLimit. Every step that stops before the limit is solved exactly
/// as without it. A node limit, unlike a time limit, stops a model at the same point on every
/// machine, so a seed's game stays the same.
inline constexpr int64_t kNodeLimit = 10;

/// The simple-walk search's extensions per step at most (about 1 microsecond each; online_walks.h)
/// to prove its plan (paper-9x9 random k = 25, seed 2030, t0 = 0: it finds the optimum at 934k).
inline constexpr int64_t kSearchBudget = 2'000'000;
/// The extensions of each of the two searches that follow one that proved no plan, under the DP
/// with the LP relaxation's visit penalties (online_model.cpp). On paper-9x9 random k = 25 they
/// prove most of the steps the first search cannot (seed 2071: all 5).
inline constexpr int64_t kSecondSearchBudget = 2'000'000;

/// How long the DP's searches may look for a plan GLPK then only confirms. They change no
/// optimum, only how many steps end proven (the others at kNodeLimit).
struct SearchBudgets {
  int64_t first = kSearchBudget;
  int64_t second = kSecondSearchBudget;  ///< 0: no second search
};

struct OnlineConfig {
  OnlineFormulation formulation = OnlineFormulation::kLegByLeg;  ///< O2 / 5.5.1
  double phi = 100000;  ///< importance of avoiding adversaries (5.4 `importance`; paper: unset)
  /// r_i of an uncollected reward in the objective (O3: 100); nullopt: the reward's own value.
  /// (kExpectedReturn prices rewards as the game pays them and ignores it.)
  std::optional<int> planning_reward = 100;
  /// Node cost counts time as (t - time_offset): the code's (t - 1) = 1 (5.5.3), the paper's t = 0.
  /// (kExpectedReturn counts the scheme's step reward per move instead.)
  int time_offset = 1;
  HorizonRule horizon_rule = HorizonRule::kAbsolute;  ///< O4
  int horizon = 25;      ///< T (absolute) or the slack beyond the shortest route (relative)
  int observations = 8;  ///< k, steps watched before the game (5.2; Tables 3, 7: 8)
  ObservedAdversaries observed = ObservedAdversaries::kFirstForAll;  ///< O5
  /// Dirichlet pseudo-count on every move a territory allows before anything is watched (O5: 0,
  /// no smoothing; 1: Laplace's rule).
  double prior = 0;
  /// Weigh each adversary's movement hypotheses by the moves seen (TransitionEstimate::beliefs;
  /// O5: the counts alone).
  bool weigh_movements = false;
  bool refresh_estimate = false;  ///< O6: count every adversary move seen during play
  EarlyExit early_exit = EarlyExit::kEndAsSuccess;  ///< O10: entering the exit ends the game
  std::optional<int> step_cap;                      ///< games are truncated after this many steps
  /// The risk term counts the forecast of the next this many steps only (nullopt: every step of
  /// the plan). The planner replans every step and sees the adversaries move, so far-off
  /// meetings are avoided later; the open-loop forecast of them (spread toward each territory's
  /// stationary distribution) only makes every route through a territory look alike.
  std::optional<int> risk_steps;
  /// With risk_steps: the weight of the later steps' risk (0: not counted; then a plan may put
  /// off a risk it cannot avoid forever, waiting for it to fall beyond risk_steps).
  double later_risk_weight = 0.0;
  bool prune = true;  ///< leave out the x and y no feasible walk can use
  /// With pruning: also leave out every x and y through which even the DP (online_walks.h) pays
  /// more than its best plan, give GLPK that plan as its first incumbent and, when the DP has
  /// proven it optimal, stop GLPK there. The optimum is unchanged.
  bool prune_by_bound = true;
  SearchBudgets search;  ///< with prune_by_bound
  /// kExpectedReturn: the ordered layer (ordered_walks.h) plans every step whose exact model
  /// would track more than kMaxRouteStates (time, cell, collected rewards) states; with
  /// `ordered_only`, every step (to compare the layers where both run).
  OrderedLayer ordered;
  /// Most-fractional branching: about 3x faster than GLPK's default on these models (the
  /// relaxation is usually tight but fractional), with the same optimum.
  SolveOptions solve = [] {
    SolveOptions options;
    options.branching = Branching::kMostFractional;
    options.node_limit = kNodeLimit;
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

/// The method as a careful practitioner builds it (online.cpp lists the switches): the plan's
/// expected return over whole routes with revisits, every adversary watched, a Laplace prior, the
/// estimate refreshed from every move seen, phi = step - capture.
OnlineConfig improved_online_config(const Scenario& scenario);

/// The config of `profile`.
OnlineConfig online_config(Profile profile, const Scenario& scenario);

/// Checks the config's fields (errors name the field).
Result<Ok> check_online_config(const OnlineConfig& config);

/// Checks that the config can plan on `scenario` within the planner's bounds (errors name the
/// count and the limit): the transition estimate's matrices must fit `max_bytes`; the reference
/// and paper profiles' first step must track at most
/// kMaxWalkStates states in its DP, and take at most `max_bytes` (kWalkBytesPerState each). The
/// improved profile plans any scenario (its ordered layer is bounded by OrderedLayer::states).
Result<Ok> check_online_scenario(const Scenario& scenario, const OnlineConfig& config,
                                 uint64_t max_bytes = std::numeric_limits<uint64_t>::max());

/// The most (time, cell, last move, bonus rewards) states the simple-walk DP of a reference or
/// paper step may have. A step's time is bounded by the searches' budgets (kSearchBudget,
/// kFallbackBudget, kSecondSearchBudget) and GLPK's node limit; at 27 million states (a 24x24
/// grid, 10 casualties, a random patrol, reference profile) the worst step measured took 40 s
/// and the process 1.7 GB.
inline constexpr int64_t kMaxWalkStates = int64_t{1} << 25;
/// The estimate's bytes per entry of a territory's transition matrix (size x size doubles): its
/// counts, and a forecast's copies (the mixture of the hypotheses' matrices).
inline constexpr uint64_t kMatrixBytesPerEntry = 6 * sizeof(double);
/// The memory of a simple-walk step per DP state, as measured at that size (1.7 GB / 27M, with
/// GLPK's model and the searches' tables).
inline constexpr uint64_t kWalkBytesPerState = 64;

/// The most (time, cell, collected rewards) states the exact layer of the improved planner plans
/// a step over; beyond them the ordered layer plans it. About 20 ms a step at this size (a
/// 64x64 grid's last steps with two casualties left took 96 ms at up to 2^21 states, where the
/// ordered layer took 3 ms).
inline constexpr int64_t kMaxRouteStates = int64_t{1} << 20;

/// Watches the adversaries as the config says (its observations, observed adversaries and prior).
Result<TransitionEstimate> observe_adversaries(const Scenario& scenario, const OnlineConfig& config,
                                               uint64_t seed);

/// The game rules a config plays under: the scenario's, with its early-exit rule and step cap.
Rules online_rules(const Scenario& scenario, const OnlineConfig& config);

// ---------------------------------------------------------------------------------------------
// The model of one step

/// One planning problem and how to read its first move.
struct OnlineModel {
  MipModel mip;
  int t0 = 0;
  int horizon_end = 0;            ///< the last time of the plan (T)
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
  // The DP's answer (online_walks.h), with pruning only.
  /// No plan has a lower objective (the DP's least cost: the optimum for kExpectedReturn, the
  /// (node, time) relaxation's for the simple-walk formulations, raised to the LP relaxation's
  /// and the penalized DP's after a second search; +infinity when no walk reaches a destination
  /// in time).
  double relaxation_bound = kInfinity;
  /// The DP's best plan as one value per column (empty: none found), a feasible solution of `mip`.
  std::vector<double> incumbent;
  double incumbent_objective = kInfinity;  ///< its objective
  /// No plan costs less than the incumbent: the DP is exact (kExpectedReturn), or the simple walk
  /// meets the relaxation's bound, or the search for it was exhaustive.
  bool incumbent_optimal = false;
  int64_t search_nodes = 0;  ///< partial walks the simple-walk search extended
  /// The first search's walk came from its last pass (online_walks.h); a second search may have
  /// replaced it.
  bool fallback_walk = false;
  /// The search proved no plan, so the LP relaxation was solved for the DP's visit penalties and
  /// searched again under them (online_model.cpp); lp_seconds: GLPK's time on that LP.
  bool second_search = false;
  double lp_seconds = 0;
  /// The objective the columns were pruned against (nullopt: none).
  std::optional<double> bound;
};

struct ModelOptions {
  bool with_names = false;  ///< name columns and rows (for write_cplex_lp)
  /// With pruning: leave out every x and y through which even the DP costs more than this
  /// objective, a known plan's (the optimal plans survive), when it is lower than the DP's own
  /// plan.
  std::optional<double> bound;
};

/// The time-expanded MIP for the ongoing `state`.
OnlineModel build_online_model(const Scenario& scenario, const OnlineConfig& config,
                               const TransitionEstimate& estimate, const State& state,
                               const ModelOptions& options = {});

// ---------------------------------------------------------------------------------------------
// The planner and one replication

/// Statistics of one step's solve (status, size and objective of its model).
/// Which model answered a step.
enum class PlanLayer : uint8_t {
  kModel,     ///< the profile's own formulation (every profile but improved)
  kExact,     ///< improved: the DP over (time, cell, collected rewards), its exact optimum
  kOrdered,   ///< improved: the order, then the DP over (time, cell, stage) to an exit
  kReceding,  ///< improved: the order, the DP over its first stages, the rest at its length
};

/// "model", "exact", "ordered" or "receding".
std::string_view plan_layer_name(PlanLayer layer);

struct PlanStats {
  PlanLayer layer = PlanLayer::kModel;
  SolveStatus status = SolveStatus::kError;
  int rows = 0;  ///< after pruning
  int columns = 0;
  int64_t nonzeros = 0;
  int64_t nodes = 0;  ///< branch-and-bound nodes
  /// GLPK's clock: the MIP solve, and the LP relaxation the model's second search solved
  /// (OnlineModel::lp_seconds)
  double seconds = 0;
  double objective = 0;
  int64_t search_nodes = 0;  ///< partial walks the DP's simple-walk searches extended
  /// GLPK was given a first incumbent and the first search had found it only in its last pass
  /// (online_walks.h, kFallbackBudget: out of budget before any walk), unproven; a second search
  /// may have replaced it by a better one.
  bool fallback_walk = false;
  /// The first search proved no plan and a second one ran, under the LP relaxation's penalties
  /// (OnlineModel::second_search).
  bool second_search = false;
  bool dp_optimal = false;  ///< the DP had proven its plan (GLPK's first incumbent) optimal
  /// The whole decision: building the model (the DP and its searches) and solving it, by the
  /// planner's clock (OnlinePlanner::set_clock; 0 without one).
  double decision_seconds = 0;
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
/// A clock in seconds, from the front end (the core reads none): it times whole decisions.
using Clock = std::function<double()>;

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
  /// Times every decision with `clock` (PlanStats::decision_seconds).
  void set_clock(Clock clock) { clock_ = std::move(clock); }

 private:
  SolveResult solve_model(const State& state, const OnlineModel& model, const SolveOptions& options,
                          std::span<const double> incumbent, PlanStats& stats);

  /// plan(state) without the clock.
  Plan planned(const State& state);
  /// The model of `state` and the layer that builds it.
  OnlineModel build_model(const State& state, const ModelOptions& options, PlanLayer& layer);
  /// The order of the uncollected casualties for the ordered layer (online_order.cpp).
  const std::vector<int>& visit_order(const State& state);

  const Scenario* scenario_;
  OnlineConfig config_;
  TransitionEstimate estimate_;
  Plan last_plan_;
  /// The last order, from where and its length: kept while the UAV walks along it (a move along
  /// the route shortens every order by at most one, this one by exactly one).
  std::vector<int> order_;
  int order_cell_ = -1;
  int order_length_ = 0;
  ModelObserver model_observer_;
  bool model_observer_names_ = false;
  Clock clock_;
};

/// How a game ends when the planner has no move (`plan.action` is empty): kInfeasible when the
/// step's model has no solution, else kSolverError.
Ending no_plan_outcome(const Plan& plan);

struct Replication {
  Ending outcome = Ending::kSolverError;
  int total_reward = 0;  ///< the game's score: the bookkeeping of 5.3 under online_rules
  int steps = 0;
  std::vector<Action> moves;
  std::vector<PlanStats> solves;  ///< one per planned step (the last one failed, if any did)
  State final_state;
  std::string message;  ///< the planner's, when it found no plan
};

/// What a front end lends a game: an observer of every model (with names, e.g. to write it as
/// CPLEX LP) and a clock for the decisions, each optional.
struct PlannerHooks {
  ModelObserver observer;
  Clock clock;
};

/// Plays one game with the planner. `estimate` is the shared estimate of a run (5.2: the authors
/// share one per run); nullopt estimates from this seed's "observation" stream with
/// config.observations and config.observed. The adversaries draw from stream "adversary".
Result<Replication> run_online_replication(const Scenario& scenario, const OnlineConfig& config,
                                           const std::optional<TransitionEstimate>& estimate,
                                           uint64_t seed, const PlannerHooks& hooks = {});

}  // namespace casevac
