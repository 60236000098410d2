#include "casevac/session/session.h"

namespace casevac {

const MethodEntry& Session::initial_entry() {
  for (const MethodEntry& entry : method_registry()) {
    if (entry.is_default) return entry;
  }
  return method_registry().front();
}

Result<Ok> Session::configure(const RunSpec& spec, std::string_view scenario_json) {
  CASEVAC_TRY(const std::optional<Movement> movement, parse_adversary(spec.adversary));
  std::unique_ptr<const Scenario> loaded;
  if (!loaded_ || scenario_json != loaded_json_) {
    CASEVAC_TRY(Scenario parsed, parse_scenario(scenario_json));
    loaded = std::make_unique<const Scenario>(std::move(parsed));
  }
  std::shared_ptr<PreparedGame> game = game_;
  if (loaded || movement != movement_) {
    CASEVAC_TRY(game, game_of(loaded ? *loaded : *loaded_, movement));
  }
  CASEVAC_TRY(PreparedRun run, prepare_run(spec, game));
  method_.reset();  // it may refer to the old game
  if (loaded) {
    loaded_ = std::move(loaded);
    loaded_json_ = std::string(scenario_json);
  }
  movement_ = movement;
  game_ = std::move(game);
  seed_ = spec.seed;
  install(*run.entry, spec.params, std::move(run.method));
  return Ok{};
}

Result<Ok> Session::load(std::string_view scenario_json) {
  CASEVAC_TRY(Scenario parsed, parse_scenario(scenario_json));
  CASEVAC_CHECK_OK(use_scenario(std::make_unique<const Scenario>(std::move(parsed)), movement_));
  loaded_json_ = std::string(scenario_json);
  return Ok{};
}

Result<Ok> Session::set_adversary(std::optional<Movement> movement) {
  if (!loaded_) {
    movement_ = movement;
    return Ok{};
  }
  CASEVAC_CHECK_OK(use_scenario(std::make_unique<const Scenario>(*loaded_), movement));
  return Ok{};
}

Result<std::shared_ptr<PreparedGame>> Session::game_of(const Scenario& loaded,
                                                       std::optional<Movement> movement) const {
  CASEVAC_TRY(Scenario moved, with_adversary(loaded, movement));
  return std::make_shared<PreparedGame>(std::move(moved), ExactOptions{});
}

Result<Ok> Session::use_scenario(std::unique_ptr<const Scenario> loaded,
                                 std::optional<Movement> movement) {
  CASEVAC_TRY(auto game, game_of(*loaded, movement));
  CASEVAC_TRY(auto method,
              make_method(*entry_, {game->scenario(), params_, seed_, game->optimum()}));
  method_.reset();  // it refers to the old game
  loaded_ = std::move(loaded);
  game_ = std::move(game);
  movement_ = movement;
  install(*entry_, params_, std::move(method));
  return Ok{};
}

Result<std::unique_ptr<MethodAdaptor>> Session::make_current(const MethodEntry& entry,
                                                             const MethodParams& params) const {
  if (!game_) {  // no scenario yet: the parameters are checked all the same
    CASEVAC_CHECK_OK(check_params(entry, params));
    return std::unique_ptr<MethodAdaptor>();
  }
  return make_method(entry, {game_->scenario(), params, seed_, game_->optimum()});
}

Result<Ok> Session::set_method(std::string_view name, const MethodParams& params) {
  CASEVAC_TRY(const MethodEntry* entry, find_method(name));
  CASEVAC_TRY(auto method, make_current(*entry, params));
  install(*entry, params, std::move(method));
  return Ok{};
}

Result<Ok> Session::reset(uint64_t seed) {
  const uint64_t previous = seed_;
  seed_ = seed;
  auto method = make_current(*entry_, params_);
  if (!method) {
    seed_ = previous;
    return method.error();
  }
  install(*entry_, params_, std::move(method).value());
  return Ok{};
}

void Session::install(const MethodEntry& entry, const MethodParams& params,
                      std::unique_ptr<MethodAdaptor> method) {
  entry_ = &entry;
  params_ = params;
  method_ = std::move(method);
  replications_.clear();
  if (!game_) return;
  shown_rules_ = shown_game_rules(game_->scenario(), method_->rules());
  visits_.assign(game_->scenario().grid().cell_count(), 0);
  new_game();
}

void Session::new_game() {
  if (!game_) return;
  state_ = initial_state(game_->scenario());
  halted_outcome_.clear();
  halted_message_.clear();
  adversary_rng_ = Rng::stream(seed_, "adversary");
  method_rng_ = Rng::stream(seed_, "method");
  method_->new_game();
}

Snapshot Session::snapshot() const {
  Snapshot out;
  if (!game_) return out;
  const Grid& grid = game_->scenario().grid();
  out.size = game_->scenario().size();
  out.t = state_.t;
  out.score = state_.score;
  out.status = halted_outcome_.empty() ? std::string(status_name(state_.status)) : halted_outcome_;
  out.message = halted_message_;
  out.agent = grid.cell(state_.agent);
  for (int k = 0; k < game_->scenario().adversary_count(); ++k) {
    out.adversaries.push_back(grid.cell(state_.adversaries[k]));
  }
  for (int r = 0; r < game_->scenario().reward_count(); ++r) {
    out.collected.push_back(((state_.collected >> r) & 1) != 0);
  }
  out.seed = seed_;
  out.method = std::string(entry_->name);
  out.epochs = epochs();
  out.epochs_done = epochs_done();
  return out;
}

Result<Ok> Session::ready() const {
  if (!game_) return invalid_input("no scenario loaded");
  return Ok{};
}

void Session::count_visit(const State& before, const State& after) {
  if (before.t == 0) ++visits_[before.agent];
  ++visits_[after.agent];
}

Result<TrainingSlice> Session::train(int max_epochs) {
  CASEVAC_CHECK_OK(ready());
  if (!entry_->learns) {
    return invalid_input("method '" + std::string(entry_->name) +
                         "' does not learn: nothing to train");
  }
  TrainingSlice slice;
  const StepObserver count_visits = [this](const State& before, Action, const StepResult& r) {
    count_visit(before, r.next);
  };
  while (static_cast<int>(slice.episodes.size()) < max_epochs &&
         method_->epochs_done() < method_->epochs()) {
    slice.episodes.push_back(method_->train_epoch(count_visits));
  }
  slice.epochs = epochs();
  slice.epochs_done = epochs_done();
  return slice;
}

Result<Ok> Session::step(std::optional<Action> action) {
  CASEVAC_CHECK_OK(ready());
  if (state_.status != Status::kOngoing || !halted_outcome_.empty()) {
    return invalid_input("the game is over (" + snapshot().status + "): reset to play again");
  }
  if (!action) {
    CASEVAC_CHECK_OK(method_->prepare());
    if (!method_->player())
      return invalid_input("manual play: choose a move (arrow keys or the move buttons)");
    const MethodMove move = method_->next_move(state_, method_rng_);
    if (!move.action) {  // the method ends the game, as its unit would
      halted_outcome_ = move.outcome;
      halted_message_ = move.message;
      return Ok{};
    }
    action = move.action;
  } else if (!has_action(legal_action_mask(game_->scenario(), state_), *action)) {
    return invalid_input("action '" + std::string(action_name(*action)) + "' leaves the grid at " +
                         to_string(game_->scenario().grid().cell(state_.agent)));
  }
  Method* player = method_->player();
  const StepResult result =
      casevac::step(game_->scenario(), shown_rules_, state_, *action, adversary_rng_);
  if (player) player->observe(state_, *action, result);
  count_visit(state_, result.next);
  state_ = result.next;
  if (state_.status != Status::kOngoing && player) player->end_episode(state_);
  return Ok{};
}

Result<OptimumSummary> Session::optimum() {
  CASEVAC_CHECK_OK(ready());
  CASEVAC_CHECK_OK(game_->optimum().ensure());
  return OptimumSummary{game_->optimum().solution().expected_return,
                        game_->optimum().solution().success_probability,
                        game_->optimum().model().state_count()};
}

Result<std::optional<ActionValues>> Session::action_values() {
  CASEVAC_CHECK_OK(ready());
  return method_->action_values(state_);
}

std::vector<std::vector<double>> Session::forecast(int steps) const {
  std::vector<std::vector<double>> rows;
  if (!game_) return rows;
  const std::vector<double> flat = method_->forecast(state_, steps);
  const std::size_t cells = static_cast<std::size_t>(game_->scenario().grid().cell_count());
  for (std::size_t s = 0; s * cells < flat.size(); ++s) {
    rows.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(s * cells),
                      flat.begin() + static_cast<std::ptrdiff_t>((s + 1) * cells));
  }
  return rows;
}

std::vector<PlannedStep> Session::planned_path() const {
  return game_ ? method_->planned_path() : std::vector<PlannedStep>{};
}

std::vector<TransitionView> Session::transitions() const {
  return game_ ? method_->transitions() : std::vector<TransitionView>{};
}

Result<std::optional<PolicyEvaluation>> Session::evaluation() {
  CASEVAC_CHECK_OK(ready());
  return method_->evaluation();
}

uint64_t Session::replication_seed(int index) const {
  return derive_seed(seed_, "replication/" + std::to_string(index));
}

Result<UnitOutcome> Session::replicate_next() {
  CASEVAC_CHECK_OK(ready());
  const int index = static_cast<int>(replications_.size());
  CASEVAC_TRY(UnitOutcome unit, method_->run_unit(replication_seed(index), {}));
  replications_.push_back(unit);
  return unit;
}

Result<UnitOutcome> Session::run_unit(uint64_t seed) const {
  CASEVAC_CHECK_OK(ready());
  return method_->run_unit(seed, {});
}

Result<std::optional<double>> Session::unit_optimum() const {
  CASEVAC_CHECK_OK(ready());
  return method_->unit_optimum();
}

Result<std::string> Session::network_json() const {
  CASEVAC_CHECK_OK(ready());
  return method_->network_json();
}

Result<Ok> Session::load_network(std::string_view text) {
  CASEVAC_CHECK_OK(ready());
  CASEVAC_CHECK_OK(method_->load_network(text));
  new_game();
  return Ok{};
}

}  // namespace casevac
