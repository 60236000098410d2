// The interactive Session the web page drives (tested natively and under node).
#include "casevac/session.h"
#include "support.h"

using namespace casevac;

namespace {

std::string scenario_text(const std::string& name) {
  return casevac::testing::read_text(casevac::testing::assets_dir() + "/scenarios/" + name + ".json");
}

}  // namespace

TEST_CASE("a session plays the optimal game to the end") {
  Session session;
  REQUIRE(session.load(scenario_text("paper-5x5")).ok());
  const auto optimum = session.optimum();
  REQUIRE(optimum.ok());
  CHECK(optimum->expected_return == 294.0);
  while (session.state().status == Status::kOngoing) REQUIRE(session.step(std::nullopt).ok());
  CHECK(session.state().status == Status::kSuccess);
  CHECK(session.state().score == 294);
  const auto over = session.step(Action::kUp);
  REQUIRE_FALSE(over.ok());
  CHECK(over.error().message == "the game is over (success): reset to play again");
}

TEST_CASE("a session rejects bad scenarios and illegal moves with messages") {
  Session session;
  CHECK(session.step(Action::kRight).error().message == "no scenario loaded");
  CHECK(session.load("{").error().message.find("malformed JSON") == 0);
  REQUIRE(session.load(scenario_text("paper-5x5")).ok());
  CHECK(session.step(Action::kUp).error().message == "action 'up' leaves the grid at (0, 0)");
}

TEST_CASE("the same seed replays the same adversary moves") {
  Session a;
  Session b;
  REQUIRE(a.load(scenario_text("ace")).ok());
  REQUIRE(b.load(scenario_text("ace")).ok());
  a.reset(9);
  b.reset(9);
  for (int i = 0; i < 6; ++i) {
    const Action move = i % 2 ? Action::kRight : Action::kDown;
    REQUIRE(a.step(move).ok());
    REQUIRE(b.step(move).ok());
  }
  CHECK(a.state() == b.state());
}
