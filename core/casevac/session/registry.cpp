#include "casevac/session/registry.h"

#include <array>
#include <cmath>

#include "casevac/plan/online.h"

namespace casevac {

// The factories, one per adaptor file.
Result<std::unique_ptr<SessionMethod>> make_tabular_method(const MethodContext& context);
Result<std::unique_ptr<SessionMethod>> make_dqn_method(const MethodContext& context);
Result<std::unique_ptr<SessionMethod>> make_online_method(const MethodContext& context);
Result<std::unique_ptr<SessionMethod>> make_optimum_method(const MethodContext& context);
Result<std::unique_ptr<SessionMethod>> make_manual_method(const MethodContext& context);
int tabular_default_epochs(Profile profile, const Scenario& scenario);
int dqn_default_epochs(Profile profile, const Scenario& scenario);

namespace {


// Each method's profiles, the default first.
constexpr std::array kTabularProfiles{Profile::kReference, Profile::kPaper, Profile::kImproved};
constexpr std::array kDqnProfiles{Profile::kReference, Profile::kPaper, Profile::kImproved};
constexpr std::array kOnlineProfiles{Profile::kReference, Profile::kPaper, Profile::kImproved};

constexpr uint8_t bits(Param a) { return static_cast<uint8_t>(a); }
constexpr uint8_t bits(Hook a) { return static_cast<uint8_t>(a); }
template <class... Rest>
constexpr uint8_t bits(Param a, Rest... rest) { return bits(a) | bits(rest...); }
template <class... Rest>
constexpr uint8_t bits(Hook a, Rest... rest) { return bits(a) | bits(rest...); }

const std::array<MethodEntry, 5> kRegistry{{
    {"tabular", "Tabular Q-learning",
     "Epsilon-greedy tabular Q-learning (spec 3): a unit is a trial, a whole training run, after "
     "which the greedy policy is scored exactly on the game. Profile improved learns over the "
     "whole game state (adversaries included); its default budget is 5,000 epochs on 5x5 and "
     "20,000 on larger grids.",
     kTabularProfiles, bits(Param::kEpochs), bits(Hook::kTrace), true, true, &make_tabular_method,
     &tabular_default_epochs},
    {"dqn", "Deep Q-learning (DQN)",
     "Deep Q-learning (spec 4): a unit is a replication, a new network trained for up to "
     "--epochs games (stopping at the first win in the reference profile), then played greedily "
     "once.",
     kDqnProfiles, bits(Param::kEpochs, Param::kAllEpochs), bits(Hook::kTrace, Hook::kSaveModel),
     true, true, &make_dqn_method, &dqn_default_epochs},
    {"online", "Online optimization",
     "The online-optimization planner (spec 5): the adversaries watched for k steps, then a MIP "
     "solved with GLPK at every step; a unit is one game.",
     kOnlineProfiles, bits(Param::kObservations, Param::kPhi, Param::kEstimateSeed),
     bits(Hook::kTrace, Hook::kDumpLp), false, true, &make_online_method},
    {"optimum", "Exact optimum",
     "The exact optimum (value iteration over the whole game), played against the seed's "
     "adversary moves; a unit is one game.",
     {}, 0, bits(Hook::kTrace), false, true, &make_optimum_method},
    {"manual", "Manual (you fly)", "You choose every move (the page only).", {}, 0, 0, false, false,
     &make_manual_method},
}};

std::string names_of(bool (*keep)(const MethodEntry&, uint8_t), uint8_t bit) {
  std::string names;
  int count = 0;
  for (const MethodEntry& entry : kRegistry) count += keep(entry, bit);
  int seen = 0;
  for (const MethodEntry& entry : kRegistry) {
    if (!keep(entry, bit)) continue;
    ++seen;
    names += (seen == 1 ? "" : seen == count ? " or " : ", ") + std::string(entry.name);
  }
  return names;
}

}  // namespace

OptionInfo param_info(Param param) {
  switch (param) {
    case Param::kEpochs: return {"epochs", "learners: training epochs (games) of a unit"};
    case Param::kObservations:
      return {"observations", "online: steps the adversaries are watched before the game (k)"};
    case Param::kPhi: return {"phi", "online: importance of avoiding adversaries"};
    case Param::kEstimateSeed:
      return {"estimate-seed",
              "online: estimate from this seed's observations (a per-run column's estimate); "
              "default: from the game's seed"};
    case Param::kAllEpochs:
      return {"all-epochs",
              "dqn: play every epoch, a win or a capture ending only its game (a learning curve; a "
              "replication stops at its first win, and in the paper profile fails at its first "
              "capture)"};
  }
  return {"", ""};
}

OptionInfo hook_info(Hook hook) {
  switch (hook) {
    case Hook::kTrace:
      return {"trace", "Write the log as JSON lines (learners: one per epoch; planners: one per step)"};
    case Hook::kSaveModel:
      return {"save-model", "dqn: write the trained network to this file (JSON, see core/casevac/learn/mlp.h)"};
    case Hook::kDumpLp:
      return {"dump-lp", "online: write every step's model as CPLEX LP into this directory"};
  }
  return {"", ""};
}

bool MethodEntry::has_profile(Profile profile) const {
  for (Profile p : profiles) {
    if (p == profile) return true;
  }
  return false;
}

std::span<const MethodEntry> method_registry() { return kRegistry; }

Result<const MethodEntry*> find_method(std::string_view name) {
  for (const MethodEntry& entry : kRegistry) {
    if (entry.name == name) return &entry;
  }
  std::string names;
  for (const MethodEntry& entry : kRegistry) names += (names.empty() ? "" : ", ") + std::string(entry.name);
  return invalid_input("method: unknown method " + in_quotes(name) + " (available: " + names + ")");
}

std::string methods_using(Param param) {
  return names_of([](const MethodEntry& e, uint8_t bit) { return (e.params & bit) != 0; },
                  static_cast<uint8_t>(param));
}

std::string methods_offering(Hook hook) {
  return names_of([](const MethodEntry& e, uint8_t bit) { return (e.hooks & bit) != 0; },
                  static_cast<uint8_t>(hook));
}

Result<Ok> check_params(const MethodEntry& entry, const MethodParams& params) {
  if (!entry.profiles.empty() && !entry.has_profile(params.profile)) {
    std::string names;
    for (Profile p : entry.profiles) names += (names.empty() ? "" : ", ") + std::string(profile_name(p));
    return invalid_input("profile: " + std::string(entry.name) + " has no profile '" +
                         std::string(profile_name(params.profile)) + "' (it has " + names + ")");
  }
  if (params.epochs && (*params.epochs < 1 || *params.epochs > kMaxEpochs)) {
    return invalid_input("epochs: must be 1.." + std::to_string(kMaxEpochs) + " (got " +
                         std::to_string(*params.epochs) + ")");
  }
  if (params.observations && (*params.observations < 0 || *params.observations > kMaxObservations)) {
    return invalid_input("observations: must be 0.." + std::to_string(kMaxObservations) + " (got " +
                         std::to_string(*params.observations) + ")");
  }
  if (params.phi && !(std::isfinite(*params.phi) && *params.phi >= 0)) {
    return invalid_input("phi: must be a finite number >= 0");
  }
  return Ok{};
}

Result<std::unique_ptr<SessionMethod>> make_method(const MethodEntry& entry,
                                                   const MethodContext& context) {
  CASEVAC_CHECK_OK(check_params(entry, context.params));
  return entry.create(context);
}

std::optional<int> default_epochs(const MethodEntry& entry, Profile profile, const Scenario& scenario) {
  if (entry.default_epochs == nullptr) return std::nullopt;
  return entry.default_epochs(profile, scenario);
}

std::optional<double> default_phi(const MethodEntry& entry, Profile profile, const Scenario& scenario) {
  if (!entry.uses(Param::kPhi)) return std::nullopt;
  return online_config(profile, scenario).phi;
}

std::string compare_column_key(std::string_view scenario, std::string_view adversary,
                               const MethodEntry& entry, Profile profile) {
  std::string key = std::string(scenario) + "/" + std::string(adversary) + "/" + std::string(entry.name);
  if (!entry.profiles.empty()) key += "/" + std::string(profile_name(profile));
  return key;
}

std::string compare_unit_name(std::string_view column_key, int index) {
  return "compare/" + std::string(column_key) + "/" + std::to_string(index);
}

}  // namespace casevac
