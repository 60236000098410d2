// Transition matrices, their estimation from observed moves (5.2) and the risk forecast (5.3.5).
#include "casevac/plan/online.h"

#include <algorithm>
#include <cmath>

namespace casevac {
namespace {

int territory_size(const Patrol& patrol) {
  return static_cast<int>(patrol.territory().size());
}

// One move drawn with one uniform01, as the simulator draws (the last outcome absorbs rounding).
int sample_move(const AdversaryMoves& moves, double u) {
  double cumulative = 0.0;
  for (int i = 0; i < moves.count; ++i) {
    cumulative += moves.probabilities[i];
    if (u < cumulative) return moves.cells[i];
  }
  return moves.cells[moves.count - 1];
}

// `prior` on every move the territory allows: a cell's territory neighbours.
TransitionMatrix prior_counts(const Patrol& patrol, double prior) {
  TransitionMatrix counts = zero_transitions(territory_size(patrol));
  if (prior == 0.0) return counts;
  for (int cell : patrol.territory()) {
    for (int next : patrol.neighbours(cell)) {
      counts.at(patrol.position(cell), patrol.position(next)) = prior;
    }
  }
  return counts;
}

// Equal odds among the hypotheses the territory allows (clockwise and counterclockwise on loops
// only).
Beliefs initial_beliefs(const Patrol& patrol) {
  const double share = patrol.is_loop() ? 0.25 : 0.5;
  return {patrol.is_loop() ? share : 0.0, patrol.is_loop() ? share : 0.0, share, share};
}

// The probability of the move from -> to under each hypothesis, kCounted's from the counts
// before it (a row without counts and without a prior predicts as kUniform).
Beliefs move_likelihoods(const Patrol& patrol, const TransitionMatrix& counts, int from, int to) {
  const int row = patrol.position(from);
  double total = 0.0;
  for (int next : patrol.neighbours(from)) total += counts.at(row, patrol.position(next));
  const double uniform = 1.0 / static_cast<double>(patrol.neighbours(from).size());
  const double counted = total > 0.0 ? counts.at(row, patrol.position(to)) / total : uniform;
  return {patrol.is_loop() && patrol.clockwise_next(from) == to ? 1.0 : 0.0,
          patrol.is_loop() && patrol.counterclockwise_next(from) == to ? 1.0 : 0.0, uniform,
          counted};
}

// Watches one patrol for `observations` moves into adversary k's counts (and beliefs).
void observe_patrol(const Scenario& scenario, int k, int observations, Rng& rng,
                    TransitionEstimate& estimate) {
  const Patrol& patrol = scenario.patrol(k);
  int cell = patrol.start();
  for (int s = 0; s < observations; ++s) {
    const int next = sample_move(adversary_moves(patrol, cell), rng.uniform01());
    estimate.observe(scenario, k, cell, next);
    cell = next;
  }
}

// Adversary 0's counts carried to `target` by the offset between the start cells.
Result<TransitionMatrix> translated(const Scenario& scenario, const TransitionMatrix& counts,
                                    int target) {
  const Grid& grid = scenario.grid();
  const Patrol& source = scenario.patrol(0);
  const Patrol& patrol = scenario.patrol(target);
  const Cell from = grid.cell(source.start());
  const Cell to = grid.cell(patrol.start());
  std::vector<int> source_position(patrol.territory().size(), -1);
  bool translate = patrol.territory().size() == source.territory().size();
  for (std::size_t p = 0; translate && p < patrol.territory().size(); ++p) {
    const Cell cell = grid.cell(patrol.territory()[p]);
    const Cell image{cell.row - to.row + from.row, cell.col - to.col + from.col};
    translate = grid.contains(image) && source.position(grid.index(image)) >= 0;
    if (translate) source_position[p] = source.position(grid.index(image));
  }
  if (!translate) {
    return invalid_input(
        "observations: adversaries[" + std::to_string(target) +
        "].territory is not a translate of adversaries[0].territory (relative to their start "
        "cells), so adversary 0's estimate cannot be applied to it (the reference profile watches "
        "adversary 0 only, spec O5; --profile paper and --profile improved estimate each "
        "adversary from its own observations, on any layout)");
  }
  TransitionMatrix mapped = zero_transitions(territory_size(patrol));
  for (int a = 0; a < mapped.size; ++a) {
    for (int b = 0; b < mapped.size; ++b) {
      mapped.at(a, b) = counts.at(source_position[a], source_position[b]);
    }
  }
  return mapped;
}

}  // namespace

TransitionMatrix zero_transitions(int size) {
  return TransitionMatrix{size, std::vector<double>(static_cast<std::size_t>(size) * size, 0.0)};
}

TransitionMatrix exact_transitions(const Patrol& patrol) {
  TransitionMatrix matrix = zero_transitions(territory_size(patrol));
  for (int cell : patrol.territory()) {
    const AdversaryMoves moves = adversary_moves(patrol, cell);
    for (int i = 0; i < moves.count; ++i) {
      matrix.at(patrol.position(cell), patrol.position(moves.cells[i])) += moves.probabilities[i];
    }
  }
  return matrix;
}

TransitionMatrix normalised(const TransitionMatrix& counts) {
  TransitionMatrix matrix = counts;
  for (int from = 0; from < matrix.size; ++from) {
    double sum = 0.0;
    for (int to = 0; to < matrix.size; ++to) sum += matrix.at(from, to);
    if (sum == 0.0) continue;
    for (int to = 0; to < matrix.size; ++to) matrix.at(from, to) /= sum;
  }
  return matrix;
}

std::vector<double> propagate(const TransitionMatrix& matrix, int position, int steps) {
  const int n = matrix.size;
  std::vector<double> out(static_cast<std::size_t>(std::max(steps, 0)) * n, 0.0);
  std::vector<double> now(n, 0.0);
  now[position] = 1.0;
  for (int s = 0; s < steps; ++s) {
    double* next = out.data() + static_cast<std::size_t>(s) * n;
    for (int from = 0; from < n; ++from) {
      if (now[from] == 0.0) continue;
      for (int to = 0; to < n; ++to) next[to] += now[from] * matrix.at(from, to);
    }
    now.assign(next, next + n);
  }
  return out;
}

TransitionMatrix hypothesis_matrix(const Patrol& patrol, const TransitionMatrix& counts,
                                   Hypothesis h) {
  if (h == Hypothesis::kCounted) return normalised(counts);
  TransitionMatrix matrix = zero_transitions(territory_size(patrol));
  for (int cell : patrol.territory()) {
    const int from = patrol.position(cell);
    if (h == Hypothesis::kUniform) {
      for (int next : patrol.neighbours(cell)) {
        matrix.at(from, patrol.position(next)) =
            1.0 / static_cast<double>(patrol.neighbours(cell).size());
      }
    } else {
      matrix.at(from,
                patrol.position(patrol.loop_next(h == Hypothesis::kClockwise ? 0 : 1, cell))) = 1.0;
    }
  }
  return matrix;
}

TransitionMatrix TransitionEstimate::matrix(const Scenario& scenario, int adversary) const {
  if (beliefs.empty()) return normalised(counts[adversary]);
  const Patrol& patrol = scenario.patrol(adversary);
  TransitionMatrix mixture = zero_transitions(territory_size(patrol));
  for (int h = 0; h < kHypothesisCount; ++h) {
    const double weight = beliefs[adversary][h];
    if (weight == 0.0) continue;
    const TransitionMatrix m =
        hypothesis_matrix(patrol, counts[adversary], static_cast<Hypothesis>(h));
    for (std::size_t i = 0; i < m.weights.size(); ++i) mixture.weights[i] += weight * m.weights[i];
  }
  return mixture;
}

void TransitionEstimate::observe(const Scenario& scenario, int adversary, int from_cell,
                                 int to_cell) {
  const Patrol& patrol = scenario.patrol(adversary);
  if (!beliefs.empty()) {  // Bayes' rule: the weights times the move's likelihoods, renormalised
    Beliefs& b = beliefs[adversary];
    const Beliefs likelihood = move_likelihoods(patrol, counts[adversary], from_cell, to_cell);
    double total = 0.0;
    for (int h = 0; h < kHypothesisCount; ++h) total += b[h] *= likelihood[h];
    for (double& weight : b) weight /= total;  // > 0: kUniform's likelihood never is 0
  }
  counts[adversary].at(patrol.position(from_cell), patrol.position(to_cell)) += 1.0;
}

int TransitionEstimate::observed_moves(const Scenario& scenario, int adversary) const {
  double total = 0;
  for (double count : counts[adversary].weights) total += count;
  for (double pseudo : prior_counts(scenario.patrol(adversary), prior).weights) total -= pseudo;
  return static_cast<int>(std::lround(total));
}

Result<TransitionEstimate> estimate_transitions(const Scenario& scenario, int observations,
                                                ObservedAdversaries observed, uint64_t seed,
                                                double prior, bool weigh_movements) {
  if (observations < 0) return invalid_input("observations: must be >= 0");
  if (!std::isfinite(prior) || prior < 0)
    return invalid_input("prior: must be a finite number >= 0");
  Rng rng = Rng::stream(seed, "observation");
  TransitionEstimate estimate;
  estimate.observations = observations;
  estimate.prior = prior;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    estimate.counts.push_back(prior_counts(scenario.patrol(k), prior));
    if (weigh_movements) estimate.beliefs.push_back(initial_beliefs(scenario.patrol(k)));
    if (observed == ObservedAdversaries::kEach || k == 0) {
      observe_patrol(scenario, k, observations, rng, estimate);
    } else {
      CASEVAC_TRY(estimate.counts[k], translated(scenario, estimate.counts[0], k));
      if (weigh_movements) estimate.beliefs[k] = estimate.beliefs[0];  // it moves as adversary 0
    }
  }
  return estimate;
}

TransitionEstimate exact_estimate(const Scenario& scenario) {
  TransitionEstimate estimate;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    estimate.counts.push_back(exact_transitions(scenario.patrol(k)));
  }
  return estimate;
}

namespace {

// Where adversary k is after 1..steps moves from `position`: under its estimated matrix, or with
// beliefs the mixture of the hypotheses' forecasts (a deterministic patrol's stays one cell per
// step where the mixed matrix's would spread).
std::vector<double> forecast_adversary(const Scenario& scenario, const TransitionEstimate& estimate,
                                       int k, int position, int steps) {
  if (estimate.beliefs.empty()) return propagate(estimate.matrix(scenario, k), position, steps);
  const Patrol& patrol = scenario.patrol(k);
  std::vector<double> where(static_cast<std::size_t>(std::max(steps, 0)) * territory_size(patrol),
                            0.0);
  for (int h = 0; h < kHypothesisCount; ++h) {
    const double weight = estimate.beliefs[k][h];
    if (weight == 0.0) continue;
    const std::vector<double> part = propagate(
        hypothesis_matrix(patrol, estimate.counts[k], static_cast<Hypothesis>(h)), position, steps);
    for (std::size_t i = 0; i < where.size(); ++i) where[i] += weight * part[i];
  }
  return where;
}

}  // namespace

RiskForecast::RiskForecast(const Scenario& scenario, const TransitionEstimate& estimate,
                           const AdversaryCells& now, int steps)
    : steps_(std::max(steps, 0)) {
  const int cells = scenario.grid().cell_count();
  std::vector<int> covering(cells, 0);
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const Patrol& patrol = scenario.patrol(k);
    where_.push_back(forecast_adversary(scenario, estimate, k, patrol.position(now[k]), steps_));
    sizes_.push_back(territory_size(patrol));
    for (int cell : patrol.territory()) ++covering[cell];
  }
  first_.assign(cells + 1, 0);
  for (int cell = 0; cell < cells; ++cell) first_[cell + 1] = first_[cell] + covering[cell];
  covers_.resize(first_[cells]);
  std::vector<int> next(first_.begin(), first_.end() - 1);
  for (int k = 0; k < scenario.adversary_count(); ++k) {  // ascending k: the sum's order
    const Patrol& patrol = scenario.patrol(k);
    for (int cell : patrol.territory()) covers_[next[cell]++] = {k, patrol.position(cell)};
  }
}

std::vector<double> forecast_risk(const Scenario& scenario, const TransitionEstimate& estimate,
                                  const AdversaryCells& now, int steps) {
  const RiskForecast forecast(scenario, estimate, now, steps);
  const int cells = scenario.grid().cell_count();
  std::vector<double> risk(static_cast<std::size_t>(forecast.steps()) * cells, 0.0);
  for (int s = 1; s <= forecast.steps(); ++s) {
    for (int cell = 0; cell < cells; ++cell) {
      risk[static_cast<std::size_t>(s - 1) * cells + cell] = forecast.at(cell, s);
    }
  }
  return risk;
}

}  // namespace casevac
