// The exact optimum as the front ends use it: the optimal policy of the scenario's game (default
// rules), played against the seed's adversary moves.
#include "casevac/methods/json_forms.h"
#include "casevac/methods/method_adaptor.h"
#include "casevac/plan/optimal_method.h"

namespace casevac {
namespace {

using nlohmann::json;

class OptimumSessionMethod final : public MethodAdaptor {
 public:
  OptimumSessionMethod(const Scenario& scenario, ExactOptimum& optimum)
      : MethodAdaptor(scenario), rules_(default_rules(scenario)), optimum_(&optimum) {}

  const Rules& rules() const override { return rules_; }
  // Without its exact model this method has no games: the model's limit is its error.
  Result<std::optional<double>> unit_optimum() const override {
    CASEVAC_CHECK_OK(optimum_->ensure());
    return std::optional<double>(optimum_->solution().expected_return);
  }

  // One game: streams "adversary" and "method" of the seed, as every shown game.
  Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& hooks) const override {
    CASEVAC_CHECK_OK(optimum_->ensure());
    const ExactSolution& solution = optimum_->solution();
    OptimalMethod optimal(optimum_->model(), solution);
    Rng adversary = Rng::stream(seed, "adversary");
    Rng own = Rng::stream(seed, "method");
    StepObserver on_step;
    if (hooks.trace) {
      on_step = [&](const State& before, Action action, const StepResult& r) {
        hooks.trace(dump({{"t", before.t},
                          {"action", action_name(action)},
                          {"agent", r.next.agent},
                          {"reward", r.reward},
                          {"status", status_name(r.next.status)}}));
      };
    }
    const State end =
        play_episode(scenario(), rules_, optimal, adversary, own, on_step).final_state;
    UnitOutcome unit;
    unit.seed = seed;
    score_by_game(end, unit);
    unit.optimum = solution.expected_return;
    unit.steps = end.t;
    unit.policy = {solution.success_probability, solution.expected_return};
    unit.record = dump({{"outcome", outcome_name(unit)}, {"reward", end.score}, {"steps", end.t}});
    unit.report = dump({{"exact_optimum", solution.expected_return},
                        {"success_probability", solution.success_probability},
                        {"outcome", outcome_name(unit)},
                        {"reward", end.score},
                        {"steps", end.t}});
    return unit;
  }

  Result<Ok> prepare() override {
    CASEVAC_CHECK_OK(optimum_->ensure());
    if (!player_)
      player_ = std::make_unique<OptimalMethod>(optimum_->model(), optimum_->solution());
    return Ok{};
  }
  Method* player() override { return player_.get(); }

  Result<std::optional<ActionValues>> action_values(const State& state) override {
    CASEVAC_CHECK_OK(prepare());
    const ExactModel& model = optimum_->model();
    const ExactSolution& solution = optimum_->solution();
    if (model.horizon()) return std::optional<ActionValues>();  // values depend on t
    return std::optional<ActionValues>(action_values_around(
        scenario(), state,
        [&](const State& s, Action a) {
          double q = 0;
          for (const auto& t : model.transitions(model.index_of(s), a)) {
            q += t.probability * (t.reward + (t.next >= 0 ? solution.values[t.next] : 0.0));
          }
          return q;
        },
        [&](const State& s) {
          return solution.policy.at(model.index_of(s), 0, model.state_count());
        }));
  }

  Result<std::optional<PolicyEvaluation>> evaluation() override {
    CASEVAC_CHECK_OK(prepare());
    if (optimum_->solution().policy.time_dependent) return std::optional<PolicyEvaluation>();
    CASEVAC_TRY(PolicyEvaluation e,
                evaluate_policy(optimum_->model(), optimum_->solution().policy.actions));
    return std::optional<PolicyEvaluation>(e);
  }

 private:
  Rules rules_;
  ExactOptimum* optimum_;
  std::unique_ptr<OptimalMethod> player_;
};

}  // namespace

std::span<const RecordField> optimum_record_fields() {
  using F = RecordField;
  static constexpr RecordField kFields[] = {
      {"/outcome", F::kString}, {"/reward", F::kNumber}, {"/steps", F::kNumber}};
  return kFields;
}

Result<std::unique_ptr<MethodAdaptor>> make_optimum_method(const MethodContext& c) {
  return std::unique_ptr<MethodAdaptor>(
      std::make_unique<OptimumSessionMethod>(c.scenario, c.optimum));
}

}  // namespace casevac
