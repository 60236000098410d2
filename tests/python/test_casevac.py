"""The Python module against the command line: the same optimum, scores, units and games.

Run by ctest (python_tests) with PYTHONPATH on the built module, CASEVAC_CLI the casevac binary
and CASEVAC_ASSETS_DIR the assets. Standard library and numpy only.
"""
import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import casevac

ASSETS = os.environ["CASEVAC_ASSETS_DIR"]
CLI = os.environ["CASEVAC_CLI"]


def scenario_file(name):
    return os.path.join(ASSETS, "scenarios", f"{name}.json")


def cli(*args):
    """casevac ARGS: (exit code, stdout, stderr)."""
    done = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=600)
    return done.returncode, done.stdout, done.stderr


def random_episode(env, seed, rng):
    obs, info = env.reset(seed=seed)
    rewards = []
    while True:
        action = int(rng.choice(np.flatnonzero(info["action_mask"])))
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        if terminated or truncated:
            return rewards, info


class ExactTest(unittest.TestCase):
    def test_the_optimum_of_the_paper_5x5_game_is_294(self):
        five = casevac.load_scenario(scenario_file("paper-5x5"))
        optimum = casevac.optimum(five)
        self.assertEqual(optimum["expected_return"], 294.0)
        self.assertEqual(optimum["success_probability"], 1.0)
        self.assertEqual(optimum["states"], five.states)
        code, out, _ = cli("optimum", "--scenario", scenario_file("paper-5x5"), "--json")
        self.assertEqual(code, 0)
        self.assertEqual(json.loads(out)["expected_return"], optimum["expected_return"])

    def test_the_optimal_policy_evaluates_to_the_optimum(self):
        for name, adversary in (("paper-5x5", None), ("paper-9x9", "random"), ("ace", None)):
            with self.subTest(name=name):
                game = casevac.load_scenario(scenario_file(name))
                policy = casevac.optimal_policy(game, adversary)
                self.assertEqual(policy.shape, (game.states,))
                scored = casevac.evaluate_policy(game, policy, adversary)
                optimum = casevac.optimum(game, adversary)["expected_return"]
                self.assertAlmostEqual(scored["expected_return"], optimum, places=6)
                self.assertEqual(scored["exact_optimum"], optimum)
                self.assertTrue(scored["successful"])

    def test_a_policy_file_scores_the_same_from_python_and_the_cli(self):
        five = casevac.load_scenario(scenario_file("paper-5x5"))
        policy = casevac.optimal_policy(five, "random")
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "policy.json")
            with open(path, "w") as f:
                f.write(casevac.policy_json(policy))
            self.assertTrue(np.array_equal(casevac.load_policy(path), policy))
            code, out, err = cli("score", "--scenario", scenario_file("paper-5x5"), "--policy", path,
                                 "--adversary", "random", "--json")
            self.assertEqual(code, 0, err)
            score = json.loads(out)
            self.assertAlmostEqual(score["regret"], 0.0, places=9)
            self.assertEqual(score["expected_return"],
                             casevac.evaluate_policy(five, policy, "random")["expected_return"])

    def test_bad_input_raises_the_clis_one_line_message(self):
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "bad.json")
            with open(path, "w") as f:
                json.dump({"name": "bad", "size": 5, "start": [0, 0], "exits": [[4, 4]],
                           "rewards": [{"cell": [4, 4]}], "adversaries": []}, f)
            with self.assertRaises(ValueError) as raised:
                casevac.load_scenario(path)
            code, _, err = cli("optimum", "--scenario", path)
            self.assertEqual(code, 2)
            self.assertEqual(err.strip(), f"casevac optimum: {raised.exception}")
        five = casevac.load_scenario(scenario_file("paper-5x5"))
        with self.assertRaises(ValueError) as raised:
            casevac.run(five, "tabular", phi=3)
        code, _, err = cli("run", "--scenario", scenario_file("paper-5x5"), "--method", "tabular",
                           "--phi", "3")
        self.assertEqual(err.strip(), f"casevac run: --{raised.exception}")
        with self.assertRaises(ValueError):
            casevac.evaluate_policy(five, np.zeros(3, dtype=int))  # not one action per state
        with self.assertRaisesRegex(ValueError, "leaves the grid"):
            casevac.evaluate_policy(five, np.zeros(five.states, dtype=int))  # up, off row 0


class EnvTest(unittest.TestCase):
    def test_random_policy_episodes_end(self):
        rng = np.random.default_rng(7)
        for name in ("paper-5x5", "ace"):
            env = casevac.Env(casevac.load_scenario(scenario_file(name)))
            for seed in range(10):
                _, info = random_episode(env, seed, rng)
                self.assertNotEqual(info["status"], "ongoing")
                self.assertIsNone(info["state_index"])  # a finished game is no model state

    def test_the_same_seed_gives_the_same_episode(self):
        five = casevac.load_scenario(scenario_file("paper-5x5"))
        episodes = [random_episode(casevac.Env(five, "random"), 11, np.random.default_rng(3))
                    for _ in range(2)]
        self.assertEqual(episodes[0][0], episodes[1][0])
        first, _ = casevac.Env(five, "random").reset(seed=11)
        again, info = casevac.Env(five, "random").reset(seed=11)
        self.assertTrue(np.array_equal(first, again))
        self.assertEqual(first.dtype, np.float32)
        self.assertEqual(info["state_index"], 0)

    def test_the_env_replays_a_casevac_run_game_move_for_move(self):
        moves = {"up": 0, "right": 1, "down": 2, "left": 3}
        for name, adversary, seed in (("paper-5x5", "random", 4), ("ace", "scenario", 9)):
            with self.subTest(name=name):
                with tempfile.TemporaryDirectory() as work:
                    trace = os.path.join(work, "trace.jsonl")
                    code, out, err = cli("run", "--scenario", scenario_file(name), "--method",
                                         "optimum", "--adversary", adversary, "--seed", str(seed),
                                         "--trace", trace, "--json")
                    self.assertEqual(code, 0, err)
                    with open(trace) as f:
                        steps = [json.loads(line) for line in f]
                game = casevac.load_scenario(scenario_file(name))
                env = casevac.Env(game, None if adversary == "scenario" else adversary)
                _, info = env.reset(seed=seed)
                for step in steps:
                    _, reward, terminated, truncated, info = env.step(moves[step["action"]])
                    self.assertEqual(reward, step["reward"])
                self.assertTrue(terminated or truncated)
                self.assertEqual(info["score"], json.loads(out)["reward"])


class RunTest(unittest.TestCase):
    def test_run_returns_what_casevac_run_json_prints(self):
        def untimed(report):  # a report without its times (every "*seconds" field) or file
            if not isinstance(report, dict):
                return report
            return {k: untimed(v) for k, v in report.items()
                    if not k.endswith("seconds") and k != "scenario_file"}
        five = casevac.load_scenario(scenario_file("paper-5x5"))
        for method, kwargs, flags in (
                ("tabular", {"profile": "improved", "epochs": 300}, ["--profile", "improved", "--epochs", "300"]),
                ("online", {"profile": "paper", "observations": 4}, ["--profile", "paper", "--observations", "4"]),
                ("optimum", {}, [])):
            with self.subTest(method=method):
                ours = casevac.run(five, method, seed=5, **kwargs)
                code, out, err = cli("run", "--scenario", scenario_file("paper-5x5"), "--method",
                                     method, *flags, "--seed", "5", "--json")
                self.assertEqual(code, 0, err)
                theirs = json.loads(out)
                for report in (ours, theirs):  # the planner's solve times differ
                    report.get("game", {}).pop("solve_seconds", None)
                    report.get("game", {}).pop("max_solve_seconds", None)
                self.assertEqual(untimed(ours), untimed(theirs))
                self.assertEqual(ours["scenario_file"], scenario_file("paper-5x5"))


if __name__ == "__main__":
    unittest.main()
