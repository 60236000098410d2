// Manual play (the page only): the user chooses every move; there are no units.
#include "casevac/methods/method_adaptor.h"

namespace casevac {
namespace {

class ManualSessionMethod final : public MethodAdaptor {
 public:
  explicit ManualSessionMethod(const Scenario& scenario, ExactOptimum& optimum)
      : MethodAdaptor(scenario), rules_(default_rules(scenario)), optimum_(&optimum) {}
  const Rules& rules() const override { return rules_; }
  Method* player() override { return nullptr; }
  Result<std::optional<double>> unit_optimum() const override {
    return optimum_->expected_return();
  }
  Result<UnitOutcome> run_unit(uint64_t /*seed*/, const UnitHooks& /*hooks*/) const override {
    return invalid_input("manual play has no replications: choose a method");
  }

 private:
  Rules rules_;
  ExactOptimum* optimum_;
};

}  // namespace

Result<std::unique_ptr<MethodAdaptor>> make_manual_method(const MethodContext& c) {
  return std::unique_ptr<MethodAdaptor>(
      std::make_unique<ManualSessionMethod>(c.scenario, c.optimum));
}

}  // namespace casevac
