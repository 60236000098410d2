// The words every front end shares, parsed and printed once in the core: seeds, the adversary
// keyword, the movement label, quoted user text, the unit summary rule and the assert handler.
#include <stdexcept>

#include "casevac/game/rng.h"
#include "casevac/game/scenario.h"
#include "casevac/methods/unit.h"
#include "support.h"

using namespace casevac;

TEST_CASE("seeds are decimal integers 0..2^64-1 and nothing else") {
  CHECK(parse_seed("0").value() == 0);
  CHECK(parse_seed("18446744073709551615").value() == UINT64_MAX);
  CHECK(parse_seed("007").value() == 7);
  for (const char* bad :
       {"", "-1", "+1", "18446744073709551616", "1e3", " 7", "7 ", "0x10", "seven"}) {
    const auto seed = parse_seed(bad, "--seed");
    REQUIRE_FALSE(seed.ok());
    CHECK(seed.error().message ==
          "--seed: must be an integer 0..18446744073709551615 (got " + in_quotes(bad) + ")");
  }
}

TEST_CASE("the adversary keyword: scenario or a movement") {
  CHECK_FALSE(parse_adversary("scenario").value().has_value());
  CHECK(parse_adversary("random").value() == Movement::kRandom);
  CHECK(parse_adversary("sideways").error().message ==
        "adversary: unknown movement 'sideways' (expected scenario, clockwise, counterclockwise or "
        "random)");
  const Scenario five = casevac::testing::load_scenario("paper-5x5");
  CHECK(with_adversary(five, std::nullopt)->patrol(0).movement() == Movement::kClockwise);
  CHECK(with_adversary(five, Movement::kRandom)->patrol(0).movement() == Movement::kRandom);
}

TEST_CASE("the movement label names what the adversaries do") {
  CHECK(movement_label(casevac::testing::load_scenario("paper-9x9", Movement::kRandom)) ==
        "random");
  CHECK(
      movement_label(casevac::testing::scenario_from(
          R"({"name":"none","size":3,"start":[0,0],"exits":[[2,2]],"rewards":[],"adversaries":[]})")) ==
      "none");
  CHECK(movement_label(casevac::testing::scenario_from(R"({"name":"mixed","size":6,"start":[0,0],
      "exits":[[5,5]],"rewards":[],"adversaries":[
      {"start":[0,3],"territory":{"cells":[[0,3],[0,4]]},"movement":"random"},
      {"start":[3,0],"territory":{"ring":{"center":[4,1]}},"movement":"clockwise"},
      {"start":[2,4],"territory":{"cells":[[2,4],[2,5]]},"movement":"random"}]})")) ==
        "random+clockwise");
}

TEST_CASE("user text in a message is quoted on one line") {
  CHECK(in_quotes("abc") == "'abc'");
  CHECK(in_quotes("a\nb\tc\x01") == "'a\\nb\\tc\\x01'");
  CHECK(in_quotes(std::string(100, 'x')) == "'" + std::string(80, 'x') + "...'");
}

TEST_CASE("a summary averages over successful units only; over none there is no mean") {
  std::vector<UnitOutcome> units(4);
  units[0].success = true;
  units[0].reward = 294;
  units[0].optimum = 294;
  units[1].success = true;
  units[1].reward = 290;
  units[1].optimum = 294;
  units[2].reward = 93;  // a failure with a positive return (D5) is left out
  units[2].optimum = 294;
  units[3].success = true;  // successful, but its return is unknown (a policy that may not end)
  const UnitSummary summary = summarize_units(units);
  CHECK(summary.units == 4);
  CHECK(summary.successes == 3);
  CHECK(summary.mean_reward == 292);
  CHECK(summary.mean_regret == 2);
  const UnitSummary none = summarize_units({});
  CHECK(none.units == 0);
  CHECK_FALSE(none.mean_reward.has_value());
  CHECK_FALSE(none.mean_regret.has_value());
  std::vector<UnitOutcome> failures(2);
  CHECK_FALSE(summarize_units(failures).mean_reward.has_value());
}

namespace {
[[noreturn]] void throwing_handler(const char* expression, const char* /*file*/, int /*line*/) {
  throw std::logic_error(expression);
}
}  // namespace

TEST_CASE("a failed check calls the installed handler") {
  const AssertHandler previous = set_assert_handler(&throwing_handler);
  const int one = 1;
  CHECK_THROWS_WITH(CASEVAC_ASSERT(one == 2), "one == 2");
  CHECK((set_assert_handler(previous) == &throwing_handler));
}
