// optimum SCENARIO.json: the scenario's exact optimum, and one game played with its optimal
// policy, through the installed casevac core (find_package(casevac), casevac::core).
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>

#include "casevac/game/exact.h"
#include "casevac/plan/optimal_method.h"

using namespace casevac;

// The value of `result`, or its one-line message and exit code 2 (bad input) or 1.
template <class T>
T checked(Result<T> result, const std::string& file) {
  if (!result) {
    std::cerr << file << ": " << result.error().message << "\n";
    std::exit(result.error().code == ErrorCode::kInvalidInput ? 2 : 1);
  }
  return std::move(result).value();
}

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: optimum SCENARIO.json\n";
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const Scenario scenario =
      checked(in ? parse_scenario(text.str()) : invalid_input("cannot open file"), argv[1]);
  // The whole game as a Markov decision process, and its optimal policy by value iteration.
  const ExactModel model = checked(ExactModel::build(scenario, default_rules(scenario)), argv[1]);
  const ExactSolution solution = checked(solve_optimum(model), argv[1]);
  std::cout << scenario.name() << ": optimum " << solution.expected_return << " over "
            << model.state_count() << " states, success probability "
            << solution.success_probability << "\n";
  // One game with the optimal policy (the adversaries' and the method's streams of seed 1).
  OptimalMethod optimal(model, solution);
  Rng adversaries = Rng::stream(1, "adversary");
  Rng own = Rng::stream(1, "method");
  const State end = play_episode(scenario, model.rules(), optimal, adversaries, own).final_state;
  std::cout << "one game with the optimal policy: " << status_name(end.status) << ", score "
            << end.score << " in " << end.t << " steps\n";
  return 0;
}
