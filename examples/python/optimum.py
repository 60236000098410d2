"""python3 optimum.py SCENARIO.json: the exact optimum, and one game with the optimal policy."""
import sys

import casevac

game = casevac.load_scenario(sys.argv[1])
print("optimum", casevac.optimum(game)["expected_return"])
policy = casevac.optimal_policy(game)  # an action per exact state (numpy)
env = casevac.Env(game)
obs, info = env.reset(seed=1)
total, done = 0, False
while not done:
    obs, reward, terminated, truncated, info = env.step(int(policy[info["state_index"]]))
    total, done = total + reward, terminated or truncated
print("one game with the optimal policy: score", total)
