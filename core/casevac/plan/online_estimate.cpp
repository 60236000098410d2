// Transition matrices, their estimation from observed moves (5.2) and the risk forecast (5.3.5).
#include "casevac/plan/online.h"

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

TransitionMatrix observe_patrol(const Patrol& patrol, int observations, double prior, Rng& rng) {
  TransitionMatrix counts = prior_counts(patrol, prior);
  int cell = patrol.start();
  for (int s = 0; s < observations; ++s) {
    const int next = sample_move(adversary_moves(patrol, cell), rng.uniform01());
    counts.at(patrol.position(cell), patrol.position(next)) += 1.0;
    cell = next;
  }
  return counts;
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

void TransitionEstimate::observe(const Scenario& scenario, int adversary, int from_cell,
                                 int to_cell) {
  const Patrol& patrol = scenario.patrol(adversary);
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
                                                double prior) {
  if (observations < 0) return invalid_input("observations: must be >= 0");
  if (!std::isfinite(prior) || prior < 0) return invalid_input("prior: must be a finite number >= 0");
  Rng rng = Rng::stream(seed, "observation");
  TransitionEstimate estimate;
  estimate.observations = observations;
  estimate.prior = prior;
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    if (observed == ObservedAdversaries::kEach || k == 0) {
      estimate.counts.push_back(observe_patrol(scenario.patrol(k), observations, prior, rng));
    } else {
      CASEVAC_TRY(TransitionMatrix mapped, translated(scenario, estimate.counts[0], k));
      estimate.counts.push_back(std::move(mapped));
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

std::vector<double> forecast_risk(const Scenario& scenario, const TransitionEstimate& estimate,
                                  const AdversaryCells& now, int steps) {
  const int cells = scenario.grid().cell_count();
  std::vector<double> risk(static_cast<std::size_t>(std::max(steps, 0)) * cells, 0.0);
  for (int k = 0; k < scenario.adversary_count(); ++k) {
    const Patrol& patrol = scenario.patrol(k);
    const int n = territory_size(patrol);
    const std::vector<double> where = propagate(estimate.matrix(k), patrol.position(now[k]), steps);
    for (int s = 0; s < steps; ++s) {
      for (int p = 0; p < n; ++p) {
        risk[static_cast<std::size_t>(s) * cells + patrol.territory()[p]] +=
            where[static_cast<std::size_t>(s) * n + p];
      }
    }
  }
  return risk;
}

}  // namespace casevac
