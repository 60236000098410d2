// The `casevac` Python module (pybind11 + numpy): the same core as the CLI and the page, for
// researchers whose agents live in Python. A table over the core, with no logic of its own:
//   load_scenario(path_or_json)                         a Scenario (the file's, validated)
//   optimum(scenario, adversary=None)                   the exact optimum
//   optimal_policy(scenario, adversary=None)            its actions by exact state (numpy)
//   evaluate_policy(scenario, policy, adversary=None)   the exact value of any stationary policy
//   Env(scenario, adversary=None, seed=None)            Gymnasium's reset/step API over the game
//   run(scenario, method, profile=None, seed=None, **params)   what `casevac run --json` prints
//   policy_json(policy), load_policy(path_or_json)      the policy file of `casevac score`
// Bad input raises ValueError with the core's one-line message (the CLI's, without its prefix);
// an exact model beyond the memory limit (set_exact_memory_limit, 1 GiB by default) likewise.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "casevac/game/exact.h"
#include "casevac/game/input_limits.h"
#include "casevac/game/policy_file.h"
#include "casevac/methods/environment.h"
#include "casevac/methods/run_spec.h"

namespace py = pybind11;
using namespace casevac;

namespace {

// Seconds on the steady clock: the clock the planner's decisions are timed with, as on the CLI.
double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ExactOptions exact_limits;  // set_exact_memory_limit

template <class T>
T value_or_raise(Result<T> result) {
  if (!result) {
    if (result.error().code == ErrorCode::kInternal)
      throw std::runtime_error(result.error().message);
    throw py::value_error(result.error().message);
  }
  return std::move(result).value();
}

// A scenario as Python holds it: validated, with its source (a path, or "" for JSON text), and
// its games under each adversary keyword, whose exact models are built once.
class PyScenario {
 public:
  PyScenario(Scenario scenario, std::string file)
      : scenario_(std::move(scenario)), file_(std::move(file)) {}
  const Scenario& scenario() const { return scenario_; }
  const std::string& file() const { return file_; }
  std::shared_ptr<PreparedGame> game(const std::optional<std::string>& adversary) {
    const std::string keyword = adversary.value_or("scenario");
    auto& game = games_[keyword];
    if (!game) game = value_or_raise(prepare_game(scenario_, keyword, exact_limits));
    return game;
  }
  ExactOptimum& solved(const std::optional<std::string>& adversary) {
    ExactOptimum& optimum = game(adversary)->optimum();
    value_or_raise(optimum.ensure());
    return optimum;
  }

 private:
  Scenario scenario_;
  std::string file_;
  std::map<std::string, std::shared_ptr<PreparedGame>> games_;
};

// Text, or the content of the file it names (within the input limit).
std::pair<std::string, std::string> text_or_file(const std::string& path_or_json) {
  if (!path_or_json.empty() && path_or_json.find('{') == std::string::npos) {
    std::error_code ec;
    if (std::filesystem::file_size(path_or_json, ec) > kMaxInputBytes && !ec) {
      throw py::value_error(path_or_json + ": longer than the limit of 16 MiB for this file");
    }
    std::ifstream in(path_or_json, std::ios::binary);
    if (!in) throw py::value_error(path_or_json + ": cannot open file");
    std::stringstream text;
    text << in.rdbuf();
    return {text.str(), path_or_json};
  }
  return {path_or_json, ""};
}

PyScenario load_scenario(const std::string& path_or_json) {
  const auto [text, file] = text_or_file(path_or_json);
  auto scenario = parse_scenario(text);
  if (!scenario)
    throw py::value_error((file.empty() ? "" : file + ": ") + scenario.error().message);
  return PyScenario(std::move(scenario).value(), file);
}

py::dict evaluation_dict(const PolicyEvaluation& e) {
  py::dict out;
  out["expected_return"] = std::isfinite(e.expected_return)
                               ? py::object(py::float_(e.expected_return))
                               : py::object(py::none());
  out["success_probability"] = e.success_probability;
  out["reward_probability"] = e.reward_probability;
  out["termination_probability"] = e.termination_probability;
  out["always_terminates"] = e.always_terminates;
  out["successful"] = e.success_probability >= kSuccessfulPolicy;
  return out;
}

py::dict optimum_dict(PyScenario& s, const std::optional<std::string>& adversary) {
  const ExactOptimum& optimum = s.solved(adversary);
  py::dict out;
  out["expected_return"] = optimum.solution().expected_return;
  out["success_probability"] = optimum.solution().success_probability;
  out["states"] = optimum.model().state_count();
  return out;
}

py::array_t<int8_t> optimal_policy(PyScenario& s, const std::optional<std::string>& adversary) {
  const ExactOptimum& optimum = s.solved(adversary);
  const ExactPolicy& policy = optimum.solution().policy;
  const auto states = static_cast<py::ssize_t>(optimum.model().state_count());
  std::vector<py::ssize_t> shape{states};
  if (policy.time_dependent) {  // a step cap: actions[t][s]
    shape = {static_cast<py::ssize_t>(policy.actions.size()) / states, states};
  }
  py::array_t<int8_t> out(shape);
  int8_t* data = out.mutable_data();
  for (std::size_t i = 0; i < policy.actions.size(); ++i)
    data[i] = static_cast<int8_t>(policy.actions[i]);
  return out;
}

std::vector<Action> actions_of(
    const py::array_t<int64_t, py::array::c_style | py::array::forcecast>& policy) {
  if (policy.ndim() != 1)
    throw py::value_error("policy: must be a 1-D array of actions (0-3), one per exact state");
  std::vector<Action> actions;
  actions.reserve(static_cast<std::size_t>(policy.size()));
  const int64_t* data = policy.data();
  for (py::ssize_t i = 0; i < policy.size(); ++i) {
    if (data[i] < 0 || data[i] >= kActionCount) {
      throw py::value_error("policy: state " + std::to_string(i) + ": action " +
                            std::to_string(data[i]) + " is not 0-3 (up, right, down, left)");
    }
    actions.push_back(static_cast<Action>(data[i]));
  }
  return actions;
}

py::dict evaluate_policy_dict(
    PyScenario& s, const py::array_t<int64_t, py::array::c_style | py::array::forcecast>& policy,
    const std::optional<std::string>& adversary) {
  const std::vector<Action> actions = actions_of(policy);
  const ExactOptimum& optimum = s.solved(adversary);
  value_or_raise(check_policy(optimum.model(), actions));
  py::dict out =
      evaluation_dict(value_or_raise(evaluate_policy(optimum.model(), actions, exact_limits)));
  out["exact_optimum"] = optimum.solution().expected_return;
  return out;
}

// The run request of Python's arguments: params' names with '_' for the CLI's '-', True for a
// switch.
RunSpec run_spec_of(const PyScenario& s, const std::string& method,
                    const std::optional<std::string>& profile,
                    const std::optional<std::string>& adversary,
                    const std::optional<uint64_t>& seed, const py::kwargs& params) {
  RunFields fields{{"scenario", s.file().empty() ? s.scenario().name() : s.file()},
                   {"method", method}};
  if (profile) fields.emplace_back("profile", *profile);
  if (adversary) fields.emplace_back("adversary", *adversary);
  if (seed) fields.emplace_back("seed", std::to_string(*seed));
  for (const auto& [key, value] : params) {
    std::string name = py::str(key);
    std::replace(name.begin(), name.end(), '_', '-');
    if (py::isinstance<py::bool_>(value)) {
      fields.emplace_back(name, value.cast<bool>() ? "true" : "false");
    } else {
      fields.emplace_back(name, py::str(value).cast<std::string>());
    }
  }
  return value_or_raise(parse_run_fields(fields));
}

py::object run_report(PyScenario& s, const std::string& method,
                      const std::optional<std::string>& profile,
                      const std::optional<uint64_t>& seed,
                      const std::optional<std::string>& adversary, const py::kwargs& params) {
  const RunSpec spec = run_spec_of(s, method, profile, adversary, seed, params);
  const auto started = std::chrono::steady_clock::now();
  const PreparedRun prepared = value_or_raise(prepare_run(spec, s.game(spec.adversary)));
  const UnitOutcome unit =
      value_or_raise(prepared.method->run_unit(spec.seed, UnitHooks::timed(steady_seconds)));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  py::dict report =
      py::module_::import("json").attr("loads")(run_report_json(spec, prepared, unit));
  report["scenario_file"] =
      s.file().empty() ? py::object(py::none()) : py::object(py::str(s.file()));
  report["seconds"] = seconds;
  return report;
}

// Gymnasium's API over the core's Environment (reset(seed=...) -> (obs, info); step(a) -> (obs,
// reward, terminated, truncated, info)), without depending on gymnasium.
class Env {
 public:
  Env(PyScenario& s, const std::optional<std::string>& adversary, std::optional<uint64_t> seed)
      : env_(s.game(adversary)->scenario()), seed_(seed.value_or(0)) {}

  py::tuple reset(std::optional<uint64_t> seed) {
    seed_ = seed ? *seed : episodes_ == 0 ? seed_ : seed_ + 1;
    ++episodes_;
    env_.reset(seed_);
    return py::make_tuple(observation(), info());
  }

  py::tuple step(int action) {
    if (action < 0 || action >= kActionCount) {
      throw py::value_error("action: must be 0-3 (up, right, down, left), got " +
                            std::to_string(action));
    }
    const Environment::Step step = value_or_raise(env_.step(static_cast<Action>(action)));
    return py::make_tuple(observation(), step.reward, step.terminated, step.truncated, info());
  }

  int observation_size() const { return env_.observation_size(); }
  uint64_t seed() const { return seed_; }

 private:
  py::array_t<float> observation() const {
    py::array_t<float> out(env_.observation_size());
    env_.observe(std::span<float>(out.mutable_data(), static_cast<std::size_t>(out.size())));
    return out;
  }
  py::dict info() const {
    py::dict out;
    const auto index = env_.state_index();
    out["state_index"] = index ? py::object(py::int_(*index)) : py::object(py::none());
    py::array_t<bool> mask(kActionCount);
    for (int a = 0; a < kActionCount; ++a) {
      mask.mutable_data()[a] = has_action(env_.action_mask(), static_cast<Action>(a));
    }
    out["action_mask"] = mask;
    out["t"] = env_.state().t;
    out["score"] = env_.state().score;
    out["status"] = std::string(status_name(env_.state().status));
    out["seed"] = seed_;
    return out;
  }

  Environment env_;
  uint64_t seed_;
  int episodes_ = 0;
};

std::string policy_text(
    const py::array_t<int64_t, py::array::c_style | py::array::forcecast>& policy) {
  return policy_json(actions_of(policy));
}

py::array_t<int8_t> load_policy(const std::string& path_or_json) {
  const auto [text, file] = text_or_file(path_or_json);
  auto actions = parse_policy(text);
  if (!actions) throw py::value_error((file.empty() ? "" : file + ": ") + actions.error().message);
  py::array_t<int8_t> out(static_cast<py::ssize_t>(actions->size()));
  for (std::size_t i = 0; i < actions->size(); ++i)
    out.mutable_data()[i] = static_cast<int8_t>((*actions)[i]);
  return out;
}

}  // namespace

PYBIND11_MODULE(casevac, m) {
  m.doc() =
      "casevac: UAV reward-collecting games, their exact optimum, and an exact score for any "
      "policy";
  py::class_<PyScenario>(m, "Scenario")
      .def_property_readonly("name", [](const PyScenario& s) { return s.scenario().name(); })
      .def_property_readonly("size", [](const PyScenario& s) { return s.scenario().size(); })
      .def_property_readonly("file", [](const PyScenario& s) { return s.file(); })
      .def_property_readonly("states",
                             [](const PyScenario& s) { return game_state_count(s.scenario()); })
      .def_property_readonly(
          "json", [](const PyScenario& s) { return scenario_to_json(s.scenario().spec()); })
      .def("__repr__",
           [](const PyScenario& s) { return "<casevac.Scenario " + s.scenario().name() + ">"; });
  m.def("load_scenario", &load_scenario, py::arg("path_or_json"),
        "A scenario from a file path or JSON text, validated as the CLI validates it");
  m.def("optimum", &optimum_dict, py::arg("scenario"), py::arg("adversary") = py::none(),
        "The exact optimum: {expected_return, success_probability, states}");
  m.def("optimal_policy", &optimal_policy, py::arg("scenario"), py::arg("adversary") = py::none(),
        "The optimal action (0-3: up, right, down, left) of every exact state (with a step cap: "
        "one row per step)");
  m.def("evaluate_policy", &evaluate_policy_dict, py::arg("scenario"), py::arg("policy"),
        py::arg("adversary") = py::none(),
        "The exact value of a stationary policy (an action per exact state): expected_return "
        "(None when it may run forever), success_probability, ..., exact_optimum");
  m.def("run", &run_report, py::arg("scenario"), py::arg("method"), py::arg("profile") = py::none(),
        py::arg("seed") = py::none(), py::arg("adversary") = py::none(),
        "One unit of a method, as `casevac run --json` prints it; parameters by name "
        "(epochs=..., observations=..., phi=..., estimate_seed=..., all_epochs=True)");
  m.def("policy_json", &policy_text, py::arg("policy"), "The policy file of `casevac score`");
  m.def("load_policy", &load_policy, py::arg("path_or_json"), "A policy file's actions");
  m.def(
      "set_exact_memory_limit", [](uint64_t bytes) { exact_limits.max_bytes = bytes; },
      py::arg("bytes"), "The exact model's memory limit (default 1 GiB)");
  py::class_<Env>(m, "Env")
      .def(py::init<PyScenario&, const std::optional<std::string>&, std::optional<uint64_t>>(),
           py::arg("scenario"), py::arg("adversary") = py::none(), py::arg("seed") = py::none(),
           py::keep_alive<1, 2>())
      .def("reset", &Env::reset, py::arg("seed") = py::none(),
           "A new game: (observation, info). Without a seed, the previous episode's seed + 1")
      .def("step", &Env::step, py::arg("action"),
           "(observation, reward, terminated, truncated, info)")
      .def_property_readonly("observation_size", &Env::observation_size)
      .def_property_readonly("action_count", [](const Env&) { return kActionCount; });
}
