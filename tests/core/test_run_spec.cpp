// The run request and the registry's tables: a request read from fields, written back as fields,
// JSON and a `casevac run` line, and prepared once; every parameter row reads what it writes;
// and a method registered by a test alone (the recipe for adding a method) is picked up by every
// path a front end takes.
#include <nlohmann/json.hpp>

#include "casevac/methods/run_spec.h"
#include "casevac/session/session.h"
#include "casevac/session/share.h"
#include "support.h"

using namespace casevac;
using casevac::testing::load_scenario;

namespace {

std::string request_error(const RunFields& fields) {
  const auto spec = parse_run_fields(fields);
  REQUIRE_FALSE(spec.ok());
  return spec.error().message;
}

}  // namespace

TEST_CASE("a run request reads its fields and writes them back, as fields, JSON and a command") {
  const RunFields fields{{"scenario", "my game.json"}, {"adversary", "random"},
                         {"method", "online"},         {"profile", "improved"},
                         {"observations", "25"},       {"phi", "1e5"},
                         {"estimate-seed", "9"},       {"seed", "18446744073709551615"}};
  const RunSpec spec = parse_run_fields(fields).value();
  CHECK(spec.method == "online");
  CHECK(spec.params.profile == Profile::kImproved);
  CHECK(spec.params.observations == 25);
  CHECK(spec.params.phi == 100000.0);
  CHECK(spec.params.estimate_seed == 9u);
  CHECK(spec.seed == 18446744073709551615ULL);
  const RunFields written = run_fields(spec);
  CHECK(written == RunFields{{"scenario", "my game.json"},
                             {"adversary", "random"},
                             {"method", "online"},
                             {"profile", "improved"},
                             {"observations", "25"},
                             {"phi", "100000"},
                             {"estimate-seed", "9"},
                             {"seed", "18446744073709551615"}});
  CHECK(run_fields(parse_run_fields(written).value()) == written);
  CHECK(command_line(spec, spec.scenario) ==
        "casevac run --scenario 'my game.json' --adversary random --method online --profile "
        "improved --observations 25 --phi 100000 --estimate-seed 9 --seed 18446744073709551615");
  CHECK(run_fields(parse_run_spec_json(run_spec_json(spec)).value()) == written);
  // Defaults: the method's first profile, the scenario's own movement, seed 1; a switch is a flag.
  const RunSpec dqn = parse_run_fields({{"method", "dqn"}, {"all-epochs", "true"}}).value();
  CHECK(dqn.params.profile == Profile::kReference);
  CHECK(dqn.adversary == "scenario");
  CHECK(dqn.seed == 1u);
  CHECK(command_line(dqn, "assets/scenarios/paper-5x5.json") ==
        "casevac run --scenario assets/scenarios/paper-5x5.json --method dqn --profile reference "
        "--all-epochs --seed 1");
  CHECK(command_line(parse_run_fields({{"method", "optimum"}}).value(), "it's.json") ==
        "casevac run --scenario 'it'\\''s.json' --method optimum --seed 1");
}

TEST_CASE("a run request refuses what no method could play, naming the field") {
  CHECK(request_error({{"scenario", "x"}}) == "method: missing");
  CHECK(request_error({{"method", "sarsa"}}).find("method: unknown method 'sarsa'") == 0);
  CHECK(request_error({{"method", "tabular"}, {"phi", "3"}}) ==
        "phi: applies to method online only, not to method tabular");
  CHECK(request_error({{"method", "optimum"}, {"profile", "paper"}}) ==
        "profile: method optimum has no profiles");
  CHECK(request_error({{"method", "tabular"}, {"profile", "best"}}) ==
        "profile: unknown profile 'best' (expected one of reference, paper, improved)");
  CHECK(request_error({{"method", "tabular"}, {"adversary", "up"}})
            .find("adversary: unknown movement") == 0);
  CHECK(request_error({{"method", "tabular"}, {"seed", "-1"}}).find("seed: must be an integer") ==
        0);
  CHECK(request_error({{"method", "tabular"}, {"epochs", "0x10"}}) ==
        "epochs: must be an integer (got '0x10')");
  CHECK(request_error({{"method", "tabular"}, {"epochs", "+5"}}) ==
        "epochs: must be an integer (got '+5')");
  CHECK(request_error({{"method", "online"}, {"phi", "nan"}}) ==
        "phi: must be a number (got 'nan')");
  CHECK(request_error({{"method", "dqn"}, {"all-epochs", "yes"}}) ==
        "all-epochs: must be true or false (got 'yes')");
  CHECK(request_error({{"method", "tabular"}, {"colour", "red"}}).find("unknown field 'colour'") ==
        0);
  CHECK(request_error({{"method", "tabular"}, {"method", "dqn"}}) == "method: given twice");
  CHECK(parse_run_spec_json(R"({"method": 3})").error().message ==
        "method: must be a string (got number)");
  CHECK(parse_run_spec_json(R"({"method": "dqn", "method": "tabular"})").error().message ==
        "run: method: appears twice (duplicate key)");
  // Ranges are checked once, when the run is prepared.
  const Scenario five = load_scenario("paper-5x5");
  auto game = prepare_game(five, "scenario", {});
  REQUIRE(game.ok());
  const RunSpec zero = parse_run_fields({{"method", "tabular"}, {"epochs", "0"}}).value();
  CHECK(prepare_run(zero, *game).error().message == "epochs: must be 1..10000000 (got 0)");
  CHECK(prepare_game(five, "sideways", {}).error().message.find("adversary: unknown movement") ==
        0);
}

TEST_CASE(
    "every parameter row reads back what it writes, and every method reads rows of the table") {
  for (const ParamSpec& param : param_table()) {
    CAPTURE(param.name);
    CHECK(find_param(param.name) == &param);
    CHECK(&param_spec(param.param) == &param);
    MethodParams params;
    CHECK_FALSE(param.write(params).has_value());  // unset: the profile's own
    const std::string sample = param.kind == ParamKind::kSwitch   ? "true"
                               : param.kind == ParamKind::kNumber ? "0.25"
                                                                  : "12";
    REQUIRE(param.read(sample, params).ok());
    CHECK(param.write(params) == sample);
    CHECK_FALSE(param.read("", params).ok());
  }
  uint8_t table_bits = 0;
  for (const ParamSpec& param : param_table()) table_bits |= static_cast<uint8_t>(param.param);
  for (const MethodEntry& entry : method_registry()) {
    CAPTURE(entry.name);
    CHECK((entry.params & ~table_bits) == 0);
    CHECK((entry.default_phi != nullptr) == entry.uses(Param::kPhi));
    CHECK((entry.default_epochs != nullptr) == entry.learns);
    for (Profile profile : entry.profiles) CHECK_FALSE(entry.help_for(profile).empty());
    CHECK_FALSE(entry.guide.empty());
  }
  for (Profile profile : {Profile::kReference, Profile::kPaper, Profile::kImproved}) {
    CHECK(profile_spec(profile).profile == profile);
    CHECK_FALSE(profile_spec(profile).caption.empty());
  }
}

// ---- A method registered by this test alone
// ------------------------------------------------------ The recipe for adding a method (README,
// "Adding a method"): its player (here the game room's RandomMethod), its adaptor and factory
// (below), its test (this file), a CMake line for its source, and a registry row (for a test
// method, a TestMethodRegistration). Nothing else changes: the run request, the Session and the
// share link pick it up from the registry.
namespace {

class RandomWalkAdaptor final : public MethodAdaptor {
 public:
  explicit RandomWalkAdaptor(const Scenario& scenario)
      : MethodAdaptor(scenario), rules_(default_rules(scenario)), player_(scenario) {}
  const Rules& rules() const override { return rules_; }
  Result<std::optional<double>> unit_optimum() const override { return std::optional<double>(); }
  Result<UnitOutcome> run_unit(uint64_t seed, const UnitHooks& /*hooks*/) const override {
    RandomMethod walker(scenario());
    Rng adversary = Rng::stream(seed, "adversary");
    Rng own = Rng::stream(seed, "method");
    const State end = play_episode(scenario(), rules_, walker, adversary, own).final_state;
    UnitOutcome unit;
    unit.seed = seed;
    score_by_game(end, unit);
    unit.steps = end.t;
    unit.record = nlohmann::json({{"outcome", outcome_name(unit)}}).dump();
    unit.report = unit.record;
    return unit;
  }
  Method* player() override { return &player_; }

 private:
  Rules rules_;
  RandomMethod player_;
};

Result<std::unique_ptr<MethodAdaptor>> make_random_walk(const MethodContext& context) {
  return std::unique_ptr<MethodAdaptor>(std::make_unique<RandomWalkAdaptor>(context.scenario));
}

constexpr std::array kRandomWalkProfiles{Profile::kReference};
constexpr std::array kRandomWalkHelp{ProfileHelp{Profile::kReference, "Every move at random."}};

const MethodEntry kRandomWalk{"random-walk",
                              "Random walk (test)",
                              "Uniformly random legal moves.",
                              kRandomWalkProfiles,
                              0,
                              0,
                              false,
                              true,
                              &make_random_walk,
                              nullptr,
                              nullptr,
                              kRandomWalkHelp,
                              "A test's method: every move at random.",
                              false,
                              {}};

}  // namespace

TEST_CASE("a method registered by a test alone plays through every path a front end takes") {
  const TestMethodRegistration registration(kRandomWalk);  // the registry row
  const MethodEntry& entry = *find_method("random-walk").value();
  CHECK(method_registry().back().name == "random-walk");
  // The run request and its command line.
  const RunSpec spec =
      parse_run_fields({{"scenario", "paper-5x5"}, {"method", "random-walk"}, {"seed", "4"}})
          .value();
  CHECK(command_line(spec, "x.json") ==
        "casevac run --scenario x.json --method random-walk --profile reference --seed 4");
  CHECK(parse_run_fields({{"method", "random-walk"}, {"epochs", "3"}}).error().message ==
        "epochs: applies to method tabular or dqn only, not to method random-walk");
  // Prepared once, its unit played.
  const Scenario five = load_scenario("paper-5x5");
  const PreparedRun run = prepare_run(spec, prepare_game(five, "scenario", {}).value()).value();
  CHECK(run.entry == &entry);
  const UnitOutcome unit = run.method->run_unit(4, {}).value();
  CHECK(unit.steps > 0);
  CHECK(unit.ending.has_value());
  // The page's Session plays it, from the same request.
  Session session;
  REQUIRE(
      session
          .configure(spec, testing::read_text(testing::assets_dir() + "/scenarios/paper-5x5.json"))
          .ok());
  CHECK(session.method().name == "random-walk");
  REQUIRE(session.step(std::nullopt).ok());
  CHECK(session.snapshot().t == 1);
  CHECK(session.run_unit(4).value().steps == unit.steps);
  // The share link names it and reads it back.
  SharedRun shared;
  shared.run = spec;
  const auto back = parse_share_hash(share_hash(shared), std::vector<std::string>{"paper-5x5"});
  REQUIRE((back.ok() && back->has_value()));
  CHECK((*back)->run.method == "random-walk");
}

TEST_CASE("a Session keeps its game and exact optimum while only the method or seed changes") {
  const std::string text = testing::read_text(testing::assets_dir() + "/scenarios/paper-5x5.json");
  Session session;
  RunSpec spec = parse_run_fields({{"method", "optimum"}}).value();
  REQUIRE(session.configure(spec, text).ok());
  REQUIRE(session.optimum().ok());
  const Scenario* before = &session.scenario();
  spec = parse_run_fields({{"method", "tabular"}, {"seed", "3"}}).value();
  REQUIRE(session.configure(spec, text).ok());
  CHECK(&session.scenario() == before);
  CHECK(session.seed() == 3u);
  spec.adversary = "random";
  REQUIRE(session.configure(spec, text).ok());
  CHECK(&session.scenario() != before);
  CHECK(movement_label(session.scenario()) == "random");
  // On error nothing changes.
  spec.adversary = "sideways";
  CHECK_FALSE(session.configure(spec, text).ok());
  CHECK(movement_label(session.scenario()) == "random");
  CHECK_FALSE(session.configure(spec, "{").ok());
  CHECK(session.method().name == "tabular");
}

TEST_CASE("the registry as JSON lists what the tables hold, for the page's menus") {
  const auto registry = nlohmann::json::parse(registry_json());
  REQUIRE(registry["methods"].size() == method_registry().size());
  for (std::size_t i = 0; i < method_registry().size(); ++i) {
    const MethodEntry& entry = method_registry()[i];
    const auto& method = registry["methods"][i];
    CHECK(method["name"] == entry.name);
    CHECK(method["profiles"].size() == entry.profiles.size());
    for (const auto& param : method["params"]) {
      CHECK(entry.uses(find_param(param.get<std::string>())->param));
    }
  }
  CHECK(registry["params"].size() == param_table().size());
  CHECK(registry["params"][0]["kind"] == "count");
  CHECK(registry["profiles"][0]["name"] == "improved");  // the menu's first
  // A shared run as JSON reads back as the same run and link.
  SharedRun shared;
  shared.run =
      parse_run_fields({{"scenario", "ace"}, {"method", "tabular"}, {"epochs", "5"}}).value();
  shared.trained = true;
  shared.moves = {1, 2};
  const SharedRun back = parse_shared_run_json(shared_run_json(shared)).value();
  CHECK(share_hash(back) == share_hash(shared));
  CHECK(share_hash(shared) ==
        "#scenario=ace&adversary=scenario&method=tabular&profile=reference"
        "&epochs=5&seed=1&trained=1&moves=RD");
}

TEST_CASE("every method's records hold the fields its adaptor declares, of the declared kinds") {
  const Scenario five = load_scenario("paper-5x5");
  for (const MethodEntry& entry : method_registry()) {
    if (!entry.has_cli) continue;
    for (Profile profile : entry.profiles.empty() ? std::vector<Profile>{entry.default_profile()}
                                                  : std::vector<Profile>(entry.profiles.begin(),
                                                                         entry.profiles.end())) {
      CAPTURE(entry.name);
      CAPTURE(profile_name(profile));
      RunSpec spec{.scenario = "paper-5x5",
                   .adversary = "scenario",
                   .method = std::string(entry.name),
                   .params = {},
                   .seed = 3};
      spec.params.profile = profile;
      if (entry.learns) spec.params.epochs = 5;
      const PreparedRun run = prepare_run(spec, prepare_game(five, "scenario", {}).value()).value();
      const auto record = nlohmann::json::parse(run.method->run_unit(3, {}).value().record);
      CHECK_FALSE(entry.record_fields.empty());
      for (const RecordField& field : entry.record_fields) {
        CAPTURE(field.pointer);
        const nlohmann::json::json_pointer pointer(field.pointer);
        if (!record.contains(pointer)) {
          const bool parent_absent = !record.contains(pointer.parent_pointer()) ||
                                     record.at(pointer.parent_pointer()).is_null();
          CHECK((field.presence == RecordField::kOptional ||
                 (field.presence == RecordField::kWithParent && parent_absent)));
          continue;
        }
        const auto& value = record.at(pointer);
        if (value.is_null()) {
          CHECK(field.nullable);
          continue;
        }
        CHECK(value.is_boolean() == (field.kind == RecordField::kBoolean));
        CHECK(value.is_number() == (field.kind == RecordField::kNumber));
        CHECK(value.is_string() == (field.kind == RecordField::kString));
        CHECK(value.is_object() == (field.kind == RecordField::kObject));
      }
    }
  }
}
