#include "casevac/methods/registry.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <system_error>
#include <vector>

#include <nlohmann/json.hpp>

#include "casevac/game/rng.h"

namespace casevac {

// The factories and profile defaults, one set per adaptor file.
Result<std::unique_ptr<MethodAdaptor>> make_tabular_method(const MethodContext& context);
Result<std::unique_ptr<MethodAdaptor>> make_dqn_method(const MethodContext& context);
Result<std::unique_ptr<MethodAdaptor>> make_online_method(const MethodContext& context);
Result<std::unique_ptr<MethodAdaptor>> make_optimum_method(const MethodContext& context);
Result<std::unique_ptr<MethodAdaptor>> make_manual_method(const MethodContext& context);
int tabular_default_epochs(Profile profile, const Scenario& scenario);
int dqn_default_epochs(Profile profile, const Scenario& scenario);
double online_default_phi(Profile profile, const Scenario& scenario);
std::span<const RecordField> tabular_record_fields();
std::span<const RecordField> dqn_record_fields();
std::span<const RecordField> online_record_fields();
std::span<const RecordField> optimum_record_fields();

namespace {

// ---- the parameters ---------------------------------------------------------------------------

// A count: decimal digits (a leading minus for a negative), nothing else.
Result<int> read_count(std::string_view text, std::string_view name) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size() ||
      text.front() == '+') {
    return invalid_input(std::string(name) + ": must be an integer (got " + in_quotes(text) + ")");
  }
  return value;
}

// A finite decimal number ("0.5", "1e5"): no spaces, hexadecimal, "inf" or "nan".
Result<double> read_number(std::string_view text, std::string_view name) {
  const std::string copy(text);
  char* end = nullptr;
  const double value = std::strtod(copy.c_str(), &end);
  const bool decimal =
      !copy.empty() && copy.find_first_not_of("0123456789.eE+-") == std::string::npos;
  if (!decimal || end != copy.c_str() + copy.size() || !std::isfinite(value)) {
    return invalid_input(std::string(name) + ": must be a number (got " + in_quotes(text) + ")");
  }
  return value;
}

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

constexpr std::array<ParamSpec, 5> kParams{{
    {Param::kEpochs, "epochs", "epochs", "Epochs",
     "learners: training epochs (games) of a unit; default: the profile's own budget",
     ParamKind::kCount, 1, kMaxEpochs,
     [](std::string_view text, MethodParams& p) -> Result<Ok> {
       CASEVAC_TRY(p.epochs, read_count(text, "epochs"));
       return Ok{};
     },
     [](const MethodParams& p) -> std::optional<std::string> {
       return p.epochs ? std::optional(std::to_string(*p.epochs)) : std::nullopt;
     }},
    {Param::kObservations, "observations", "k", "Observations k",
     "online: steps the adversaries are watched before the game (k); default 8", ParamKind::kCount,
     0, kMaxObservations,
     [](std::string_view text, MethodParams& p) -> Result<Ok> {
       CASEVAC_TRY(p.observations, read_count(text, "observations"));
       return Ok{};
     },
     [](const MethodParams& p) -> std::optional<std::string> {
       return p.observations ? std::optional(std::to_string(*p.observations)) : std::nullopt;
     }},
    {Param::kPhi, "phi", "phi", "phi",
     "online: importance of avoiding adversaries; default: the profile's own (100000, or for "
     "the improved profile step - capture)",
     ParamKind::kNumber, 0, 0,
     [](std::string_view text, MethodParams& p) -> Result<Ok> {
       CASEVAC_TRY(p.phi, read_number(text, "phi"));
       return Ok{};
     },
     [](const MethodParams& p) -> std::optional<std::string> {
       return p.phi ? std::optional(number_text(*p.phi)) : std::nullopt;
     }},
    {Param::kEstimateSeed, "estimate-seed", "estimate-seed", "Estimate seed",
     "online: estimate from this seed's observations (a per-run column's estimate); default: "
     "from the game's seed",
     ParamKind::kSeed, 0, 0,
     [](std::string_view text, MethodParams& p) -> Result<Ok> {
       CASEVAC_TRY(p.estimate_seed, parse_seed(text, "estimate-seed"));
       return Ok{};
     },
     [](const MethodParams& p) -> std::optional<std::string> {
       return p.estimate_seed ? std::optional(std::to_string(*p.estimate_seed)) : std::nullopt;
     }},
    {Param::kAllEpochs, "all-epochs", "all-epochs", "All epochs",
     "dqn: play every epoch, a win or a capture ending only its game (a learning curve; a "
     "replication stops at its first win, and in the paper profile fails at its first capture)",
     ParamKind::kSwitch, 0, 0,
     [](std::string_view text, MethodParams& p) -> Result<Ok> {
       if (text != "true" && text != "false") {
         return invalid_input("all-epochs: must be true or false (got " + in_quotes(text) + ")");
       }
       p.all_epochs = text == "true";
       return Ok{};
     },
     [](const MethodParams& p) -> std::optional<std::string> {
       return p.all_epochs ? std::optional<std::string>("true") : std::nullopt;
     }},
}};

constexpr std::array<HookSpec, 3> kHooks{{
    {Hook::kTrace, "trace",
     "Write the log as JSON lines (learners: one per epoch; planners: one per step)"},
    {Hook::kSaveModel, "save-model",
     "dqn: write the trained network to this file (JSON, see core/casevac/learn/mlp.h)"},
    {Hook::kDumpLp, "dump-lp", "online: write every step's model as CPLEX LP into this directory"},
}};

// In menu order: the profile that answers the paper's question first.
constexpr std::array<ProfileSpec, 3> kProfileSpecs{{
    {Profile::kImproved, "improved (as built today)",
     "the method as a careful practitioner builds it today, to answer the paper's question "
     "honestly"},
    {Profile::kReference, "reference (the authors' code)",
     "the authors' code, bugs included: it reproduces the published tables"},
    {Profile::kPaper, "paper (as described)",
     "the method as the paper describes it, without the code's bugs"},
}};

// ---- the methods ------------------------------------------------------------------------------

// Each method's profiles, the default first.
constexpr std::array kTabularProfiles{Profile::kReference, Profile::kPaper, Profile::kImproved};
constexpr std::array kDqnProfiles{Profile::kReference, Profile::kPaper, Profile::kImproved};
constexpr std::array kOnlineProfiles{Profile::kReference, Profile::kPaper, Profile::kImproved};

constexpr std::array kTabularHelp{
    ProfileHelp{Profile::kImproved,
                "The improved profile is the method as a practitioner builds it today: its "
                "table has a row for every game state (the UAV cell, each adversary's cell, the "
                "casualties picked up), so it can learn to dodge; it bootstraps from the best "
                "legal move, not after a win or capture, explores with epsilon falling from 1 to "
                "0 over the first 80% of the epochs, and averages noisy targets against a random "
                "adversary. It needs more epochs than the paper's: leave Epochs empty for its "
                "own budget (the field's placeholder), with which its greedy policy, scored "
                "exactly, came within 0.5% of the optimum on every seed we measured."},
    ProfileHelp{Profile::kReference,
                "The reference profile is the authors' code, bugs included: its table never "
                "sees the adversaries, so against a random adversary a learned route cannot "
                "dodge, and its bootstrap reads a whole row of the table (T9), so most trials "
                "fail."},
    ProfileHelp{Profile::kPaper,
                "The paper profile is the method as the paper describes it: the table never "
                "sees the adversaries, and the bootstrap reads the next cell's legal moves."},
};
constexpr std::array kDqnHelp{
    ProfileHelp{Profile::kImproved,
                "The improved profile is the method as a practitioner builds it today: it sees "
                "the whole state (the UAV, each adversary, the casualties left), masks illegal "
                "moves, learns from a replay memory of up to 100,000 moves with a target "
                "network, the Double-DQN target and the Huber loss, explores less and less, and "
                "plays every game; its greedy policy is then scored exactly."},
    ProfileHelp{Profile::kReference,
                "The reference profile is the authors' code: the network sees the UAV and the "
                "casualties, never the adversaries, can only ever choose right or down, and "
                "training stops at the first win. The published results come from that bug, "
                "since a right/down walk soon wins the 5x5 game by chance."},
    ProfileHelp{Profile::kPaper,
                "The paper profile chooses among the true moves and explores 20% of the time; "
                "the network still never sees the adversaries."},
};
constexpr std::array kOnlineHelp{
    ProfileHelp{Profile::kImproved,
                "The improved profile plans the whole route to an exit with every casualty, "
                "updates each adversary's estimate from every move it sees (a Laplace prior), "
                "forecasts from where the adversaries are now, weighs risk by the capture's cost "
                "so the plan maximises its expected return, and may wait or double back to let "
                "a patrol pass; a dynamic program hands GLPK its first plan."},
    ProfileHelp{Profile::kReference,
                "The reference profile is the authors' code: one estimate from adversary 0, "
                "never updated, and the route planned leg by leg."},
    ProfileHelp{Profile::kPaper,
                "The paper profile is the method as the paper describes it, without the code's "
                "shortcuts."},
};

constexpr uint8_t bits(Param a) {
  return static_cast<uint8_t>(a);
}
constexpr uint8_t bits(Hook a) {
  return static_cast<uint8_t>(a);
}
template <class... Rest>
constexpr uint8_t bits(Param a, Rest... rest) {
  return bits(a) | bits(rest...);
}
template <class... Rest>
constexpr uint8_t bits(Hook a, Rest... rest) {
  return bits(a) | bits(rest...);
}

std::vector<MethodEntry> make_registry() {
  std::vector<MethodEntry> entries{
      {"tabular", "Tabular Q-learning",
       "Epsilon-greedy tabular Q-learning (spec 3): a unit is a trial, a whole training run, "
       "after which the greedy policy is scored exactly on the game. Profile improved learns "
       "over the whole game state (adversaries included); its default budget is 5,000 epochs "
       "on 5x5 and 20,000 on larger grids.",
       kTabularProfiles, bits(Param::kEpochs), bits(Hook::kTrace), true, true, &make_tabular_method,
       &tabular_default_epochs, nullptr, kTabularHelp,
       "Tabular Q-learning keeps one value Q(s, a) per situation and move, and learns it by "
       "playing the game over and over: after each move, Q moves toward the reward it got plus "
       "the best value of where the UAV landed. Early epochs explore at random (epsilon near "
       "1); epsilon decays until the UAV just follows its best values. Train, then Play the "
       "learned (greedy) policy.",
       false, tabular_record_fields()},
      {"dqn", "Deep Q-learning (DQN)",
       "Deep Q-learning (spec 4): a unit is a replication, a new network trained for up to "
       "--epochs games (stopping at the first win in the reference profile), then played "
       "greedily once.",
       kDqnProfiles, bits(Param::kEpochs, Param::kAllEpochs), bits(Hook::kTrace, Hook::kSaveModel),
       true, true, &make_dqn_method, &dqn_default_epochs, nullptr, kDqnHelp,
       "Deep Q-learning replaces the table by a small neural network that maps the game to the "
       "four moves' values, trained with Adam from a replay memory (the paper's Keras model, "
       "rewritten in C++). Train, then Play the trained network's greedy policy.",
       false, dqn_record_fields()},
      {"online", "Online optimization",
       "The online-optimization planner (spec 5): the adversaries watched for k steps, then a "
       "MIP solved with GLPK at every step; a unit is one game.",
       kOnlineProfiles, bits(Param::kObservations, Param::kPhi, Param::kEstimateSeed),
       bits(Hook::kTrace, Hook::kDumpLp), false, true, &make_online_method, nullptr,
       &online_default_phi, kOnlineHelp,
       "Online optimization needs no training: before the game the UAV watches the adversaries "
       "for k moves and counts their transitions. At every step it forecasts where the "
       "adversaries may be (the cloud p_i^t), solves a small integer program for the best route "
       "(each step costs, casualties pay, risk costs phi times p_i^t), flies the first move of "
       "the plan and plans again (GLPK, in this page's WebAssembly).",
       false, online_record_fields()},
      {"optimum",
       "Exact optimum",
       "The exact optimum (value iteration over the whole game), played against the seed's "
       "adversary moves; a unit is one game.",
       {},
       0,
       bits(Hook::kTrace),
       false,
       true,
       &make_optimum_method,
       nullptr,
       nullptr,
       {},
       "The exact optimum: value iteration over every state of the game (UAV cell, adversary "
       "cells, casualties picked up) gives the best possible expected return and the moves that "
       "reach it. It sees where the adversaries are and knows how they move, so it detours only "
       "when a capture is possible. It is the yardstick for the other methods.",
       /*is_default=*/true,
       optimum_record_fields()},
      {"manual",
       "Manual (you fly)",
       "You choose every move (the page only).",
       {},
       0,
       0,
       false,
       false,
       &make_manual_method,
       nullptr,
       nullptr,
       {},
       "You fly: the arrow keys or the buttons move the UAV one cell; the adversaries move after "
       "each of your moves. The cloud shows where they may be next.",
       false,
       {}},
  };
  entries.reserve(kMaxMethods);  // a test method's registration never moves the entries
  return entries;
}

std::vector<MethodEntry>& registry() {
  static std::vector<MethodEntry> entries = make_registry();
  return entries;
}

std::string names_of(bool (*keep)(const MethodEntry&, uint8_t), uint8_t bit) {
  std::string names;
  int count = 0;
  for (const MethodEntry& entry : registry()) count += keep(entry, bit);
  int seen = 0;
  for (const MethodEntry& entry : registry()) {
    if (!keep(entry, bit)) continue;
    ++seen;
    names += (seen == 1 ? "" : seen == count ? " or " : ", ") + std::string(entry.name);
  }
  return names;
}

}  // namespace

std::span<const ParamSpec> param_table() {
  return kParams;
}

const ParamSpec& param_spec(Param param) {
  for (const ParamSpec& spec : kParams) {
    if (spec.param == param) return spec;
  }
  CASEVAC_ASSERT(false);
  return kParams[0];
}

const ParamSpec* find_param(std::string_view name) {
  for (const ParamSpec& spec : kParams) {
    if (spec.name == name) return &spec;
  }
  return nullptr;
}

std::span<const HookSpec> hook_table() {
  return kHooks;
}

const HookSpec& hook_spec(Hook hook) {
  for (const HookSpec& spec : kHooks) {
    if (spec.hook == hook) return spec;
  }
  CASEVAC_ASSERT(false);
  return kHooks[0];
}

std::span<const ProfileSpec> profile_table() {
  return kProfileSpecs;
}

const ProfileSpec& profile_spec(Profile profile) {
  for (const ProfileSpec& spec : kProfileSpecs) {
    if (spec.profile == profile) return spec;
  }
  CASEVAC_ASSERT(false);
  return kProfileSpecs[0];
}

std::string_view MethodEntry::help_for(Profile profile) const {
  for (const ProfileHelp& h : profile_help) {
    if (h.profile == profile) return h.text;
  }
  return {};
}

bool MethodEntry::has_profile(Profile profile) const {
  for (Profile p : profiles) {
    if (p == profile) return true;
  }
  return false;
}

std::span<const MethodEntry> method_registry() {
  return registry();
}

std::string registry_json() {
  using nlohmann::json;
  static constexpr const char* kKinds[] = {"count", "number", "seed", "switch"};
  json methods = json::array();
  for (const MethodEntry& e : registry()) {
    json profiles = json::array();
    json profile_help = json::object();
    for (Profile p : e.profiles) {
      profiles.push_back(profile_name(p));
      profile_help[std::string(profile_name(p))] = e.help_for(p);
    }
    json params = json::array();
    for (const ParamSpec& p : kParams) {
      if (e.uses(p.param)) params.push_back(p.name);
    }
    json hooks = json::array();
    for (const HookSpec& h : kHooks) {
      if (e.offers(h.hook)) hooks.push_back(h.name);
    }
    methods.push_back({{"name", e.name},
                       {"label", e.label},
                       {"help", e.help},
                       {"guide", e.guide},
                       {"learns", e.learns},
                       {"has_cli", e.has_cli},
                       {"profiles", profiles},
                       {"profile_help", profile_help},
                       {"params", params},
                       {"hooks", hooks}});
  }
  json params = json::array();
  for (const ParamSpec& p : kParams) {
    params.push_back({{"name", p.name},
                      {"label", p.label},
                      {"help", p.help},
                      {"kind", kKinds[static_cast<int>(p.kind)]},
                      {"min", p.min},
                      {"max", p.max}});
  }
  json profiles = json::array();
  for (const ProfileSpec& p : kProfileSpecs) {
    profiles.push_back(
        {{"name", profile_name(p.profile)}, {"caption", p.caption}, {"help", p.help}});
  }
  return json{{"methods", methods}, {"params", params}, {"profiles", profiles}}.dump();
}

TestMethodRegistration::TestMethodRegistration(const MethodEntry& entry) {
  CASEVAC_ASSERT(registry().size() < kMaxMethods && !find_method(entry.name).ok());
  registry().push_back(entry);
}

TestMethodRegistration::~TestMethodRegistration() {
  registry().pop_back();
}

Result<const MethodEntry*> find_method(std::string_view name) {
  for (const MethodEntry& entry : registry()) {
    if (entry.name == name) return &entry;
  }
  std::string names;
  for (const MethodEntry& entry : registry())
    names += (names.empty() ? "" : ", ") + std::string(entry.name);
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
    for (Profile p : entry.profiles)
      names += (names.empty() ? "" : ", ") + std::string(profile_name(p));
    return invalid_input("profile: " + std::string(entry.name) + " has no profile '" +
                         std::string(profile_name(params.profile)) + "' (it has " + names + ")");
  }
  if (params.epochs && (*params.epochs < 1 || *params.epochs > kMaxEpochs)) {
    return invalid_input("epochs: must be 1.." + std::to_string(kMaxEpochs) + " (got " +
                         std::to_string(*params.epochs) + ")");
  }
  if (params.observations &&
      (*params.observations < 0 || *params.observations > kMaxObservations)) {
    return invalid_input("observations: must be 0.." + std::to_string(kMaxObservations) + " (got " +
                         std::to_string(*params.observations) + ")");
  }
  if (params.phi && !(std::isfinite(*params.phi) && *params.phi >= 0)) {
    return invalid_input("phi: must be a finite number >= 0");
  }
  return Ok{};
}

Result<std::unique_ptr<MethodAdaptor>> make_method(const MethodEntry& entry,
                                                   const MethodContext& context) {
  CASEVAC_CHECK_OK(check_params(entry, context.params));
  return entry.create(context);
}

std::optional<int> default_epochs(const MethodEntry& entry, Profile profile,
                                  const Scenario& scenario) {
  if (entry.default_epochs == nullptr) return std::nullopt;
  return entry.default_epochs(profile, scenario);
}

std::optional<double> default_phi(const MethodEntry& entry, Profile profile,
                                  const Scenario& scenario) {
  if (entry.default_phi == nullptr) return std::nullopt;
  return entry.default_phi(profile, scenario);
}

std::string compare_column_key(std::string_view scenario, std::string_view adversary,
                               const MethodEntry& entry, Profile profile) {
  std::string key(scenario);
  key.append("/").append(adversary).append("/").append(entry.name);
  if (!entry.profiles.empty()) key.append("/").append(profile_name(profile));
  return key;
}

std::string compare_unit_name(std::string_view column_key, int index) {
  return "compare/" + std::string(column_key) + "/" + std::to_string(index);
}

}  // namespace casevac
