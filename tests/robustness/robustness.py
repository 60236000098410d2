#!/usr/bin/python3
"""casevac robustness suite: hostile inputs, flags, output paths, kills and corrupt run directories.

Usage: robustness.py --casevac BIN --assets DIR [--full] [--category NAME ...] [--jobs N]
                     [--keep DIR] [--seed S] [--timeout SECONDS] [--memory-limit-mib MIB]

Five categories (tests/robustness/README.md says what each covers and asserts): scenarios, flags,
outputs, interrupts, corruption. Each prints one summary line with its counts and then every
failing check (its command line, the expected and actual exit code, the first lines of stderr).
Exit 1 if any count is non-zero, 0 otherwise.

The quick mode (the default) runs in about a minute on 2 cores; --full runs the long probe (many
more generated and mutated inputs, more kill moments). Every run tries the same inputs: they come
from random.Random(--seed). Python 3 standard library only.
"""

import argparse
import collections
import json
import math
import os
import random
import re
import resource
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor

# ---- The scenario limits of README "Scenario files" (change here when they change) ------------
SIZE_MIN = 2            # `size`: integer 2..128
SIZE_MAX = 128
MAX_REWARDS = 32        # `rewards`: at most 32
MAX_ADVERSARIES = 16    # `adversaries`: at most 16
VALUE_LIMIT = 1_000_000  # reward values and `scheme` entries: within -1,000,000..1,000,000
NESTING_LIMIT = 64       # JSON arrays and objects nested deeper than this are refused
DEFAULT_SCHEME = {"step": -1, "reward": 200, "capture": -1000, "exit": 100}
INPUT_LIMIT_BYTES = 16 * 1024 * 1024  # a scenario or manifest file longer than this is refused

INT32_MAX = 2**31 - 1
INT32_MIN = -2**31
INT64_MAX = 2**63 - 1
UINT64_MAX = 2**64 - 1

# ---- What the probe may cost ----------------------------------------------------------------------
DEFAULT_SEED = 20240611
DEFAULT_TIMEOUT = 60.0        # seconds per command: catches endless loops, does not time anything
DEFAULT_MEMORY_LIMIT_MIB = 4096  # address space per command (RLIMIT_AS): a runaway allocation
                                 # must not take the shared machine down
JOBS_TEST_MEMORY_MIB = 1024   # `--jobs 1024` runs in this much: 1024 thread stacks do not fit
# Exact-model sizes (states = cells x territory sizes x 2^rewards) the generated scenarios may have:
# small ones run every command, medium ones the exact optimum only, huge ones must be refused at
# once on any machine (10^11 states x 128 bytes is 12.8 TB); sizes in between are not generated.
SMALL_STATES, SMALL_TRANSITIONS = 20_000, 300_000
ONLINE_MAX_SIZE = 10  # the online planner runs only up to this grid size (the reference profile's
                      # MIP takes 15-100 s a game on 25x25-32x32 grids)
MEDIUM = {"quick": (400_000, 4_000_000), "full": (2_000_000, 20_000_000)}
HUGE_STATES = 10**11

EXIT_OK, EXIT_FAILURE, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
COUNTERS = ("crashes", "timeouts", "wrong exit codes", "multi-line errors", "units lost",
            "bad results")


# =================================================================================================
# The shared runner: one command, its outcome, and the counts of a category
# =================================================================================================

class Outcome:
    """What one command did."""

    def __init__(self, args, shown, code, stdout, stderr, timed_out, seconds, signal_sent=None):
        self.args, self.shown, self.code = args, shown, code
        self.stdout, self.stderr = stdout, stderr
        self.timed_out, self.seconds, self.signal_sent = timed_out, seconds, signal_sent

    def stderr_text(self):
        return self.stderr.decode("utf-8", "replace")

    def stderr_lines(self):
        return [line for line in self.stderr_text().split("\n") if line != ""]

    def error_lines(self):
        """stderr without its warning lines: what must be exactly one line on an error."""
        return [line for line in self.stderr_lines() if "warning" not in line.lower()]

    def stderr_head(self, lines=3, width=300):
        head = self.stderr_lines()[:lines]
        return [line if len(line) <= width else line[:width] + "..." for line in head]


def untimed(value, ignore=()):
    """A unit record without its timings: every field whose name contains "seconds", at any depth
    (and the fields named in ignore)."""
    if isinstance(value, dict):
        return {k: untimed(v, ignore) for k, v in value.items()
                if "seconds" not in k and k not in ignore}
    if isinstance(value, list):
        return [untimed(v, ignore) for v in value]
    return value


def units_without_time(path, ignore=()):
    """units.jsonl as sorted canonical untimed records (tests/cli/lib.sh's units_without_time);
    lines that are not JSON objects are kept as text, so they count as differences. ignore: field
    names left out too (a corruption's own unknown field, whose record is otherwise intact)."""
    rows = []
    try:
        data = open(path, "rb").read().decode("utf-8", "replace")
    except OSError:
        return []
    for line in data.lstrip("\ufeff").split("\n"):  # (a BOM is a corruption, not a lost unit)
        if not line.strip():
            continue
        try:
            rows.append(json.dumps(untimed(json.loads(line), ignore), sort_keys=True))
        except (ValueError, RecursionError):
            rows.append("not JSON: " + line[:200])
    return sorted(rows)


def unit_name(row):
    try:
        return json.loads(row).get("unit", row)
    except (ValueError, AttributeError):
        return row


def units_differing(reference_rows, rows):
    """Units of the uninterrupted run that are missing or different, plus units that should not be
    there (doubled, foreign or torn lines): every difference, one per unit name."""
    by_name_ref, by_name = collections.defaultdict(list), collections.defaultdict(list)
    for row in reference_rows:
        by_name_ref[unit_name(row)].append(row)
    for row in rows:
        by_name[unit_name(row)].append(row)
    return sorted(name for name in set(by_name_ref) | set(by_name)
                  if sorted(by_name_ref.get(name, [])) != sorted(by_name.get(name, [])))


def units_missing(reference_rows, rows):
    """Units of the uninterrupted run whose record is nowhere in rows (extra lines are not losses)."""
    present = set(rows)
    return sorted(unit_name(row) for row in reference_rows if row not in present)


def json_strict(text):
    """Parse JSON refusing NaN and Infinity (which Python's json would accept)."""
    def refuse(constant):
        raise ValueError("non-finite constant " + constant)
    return json.loads(text, parse_constant=refuse)


def signal_name(number):
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def finite_number(value):
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def finish(process, timeout):
    """Wait for `process` at most `timeout` seconds, then kill it: (stdout, stderr, timed_out)."""
    try:
        stdout, stderr = process.communicate(timeout=timeout)
        return stdout, stderr, False
    except subprocess.TimeoutExpired:
        process.kill()
        stdout, stderr = process.communicate()
        return stdout, stderr, True


class Category:
    """One category's counts and failures. Commands run through command(); check() classifies an
    outcome against the expected exit codes (one failure kind per command, the first that applies:
    timeout, crash, wrong exit code, multi-line error, then the caller's own checks)."""

    def __init__(self, name, suite):
        self.name, self.suite = name, suite
        self.commands = 0
        self.counts = dict.fromkeys(COUNTERS, 0)
        self.failures = []  # (case index, text)
        self.notes = []
        self.slowest = []
        self.lock = threading.Lock()
        self.case_index = threading.local()

    # -- running ---------------------------------------------------------------------------------
    def command(self, args, *, cwd=None, env=None, timeout=None, stdout_closed=False, note=""):
        """Run one casevac command (args without the binary) and return its Outcome."""
        argv = [self.suite.casevac] + list(args)
        shown = self.suite.show(argv) + (f"   [{note}]" if note else "")
        if stdout_closed:  # `>&-`: the command's fd 1 is closed
            argv = ["/bin/sh", "-c", 'exec "$0" "$@" >&-'] + argv
        self.count_command()
        started = time.monotonic()
        process = self.suite.start(argv, cwd=cwd or self.suite.work, env=env or self.suite.env,
                                   stdin=subprocess.DEVNULL,
                                   stdout=None if stdout_closed else subprocess.PIPE,
                                   stderr=subprocess.PIPE)
        stdout, stderr, timed_out = finish(process, timeout or self.suite.timeout)
        outcome = Outcome(args, shown, process.returncode, stdout or b"", stderr or b"", timed_out,
                          time.monotonic() - started)
        self.timed(outcome)
        return outcome

    def count_command(self):
        with self.lock:
            self.commands += 1

    def timed(self, outcome):
        """Keep the slowest commands (the summary names them: what the time went to)."""
        with self.lock:
            self.slowest = sorted(self.slowest + [(outcome.seconds, outcome.shown)],
                                  reverse=True)[:3]

    def run_cases(self, cases, parallel=True):
        """Run case functions (each runs its commands and checks), in parallel unless told not to;
        failures are listed in case order whatever order they finished in."""
        def run(indexed):
            index, case = indexed
            self.case_index.value = index
            try:
                case()
            except Stopping:
                pass
            except Exception as error:  # a bug of the suite itself must not hide the others
                self.record("bad results", f"suite error in case {index}: {error!r}")
        if parallel and self.suite.jobs > 1:
            pool = ThreadPoolExecutor(max_workers=self.suite.jobs)
            try:
                list(pool.map(run, enumerate(cases)))
            finally:  # on Ctrl-C: start no more cases (cleanup ends the running commands)
                pool.shutdown(wait=False, cancel_futures=True)
        else:
            for item in enumerate(cases):
                run(item)

    # -- counting --------------------------------------------------------------------------------
    def record(self, counter, text, amount=1):
        with self.lock:
            self.counts[counter] += amount
            self.failures.append((getattr(self.case_index, "value", 0), counter, text))

    def describe(self, outcome, expected, problem):
        lines = [f"{problem}: {outcome.shown}",
                 f"    expected: {expected}; got: "
                 + ("timeout after %.0f s" % outcome.seconds if outcome.timed_out
                    else f"exit {outcome.code}")]
        head = outcome.stderr_head()
        lines += [f"    stderr: {line}" for line in head] or ["    stderr: (empty)"]
        return "\n".join(lines)

    def fail(self, counter, outcome, expected, problem):
        self.record(counter, self.describe(outcome, expected, problem))

    def check(self, outcome, codes, *, expected=None, one_line_codes=None, names=None,
              signal_sent=None):
        """Classify an outcome. codes: the acceptable exit codes. An exit in one_line_codes
        (default: 2, and 1 where 1 is expected) must leave exactly one stderr line (warnings
        aside); names: a regex that line must match (the flag, field or file it must name).
        signal_sent: the signal the suite sent, whose death is no crash. True if all passed."""
        codes = tuple(codes)
        if one_line_codes is None:
            one_line_codes = (EXIT_USAGE,) + ((EXIT_FAILURE,) if EXIT_FAILURE in codes else ())
        expected = expected or "exit " + " or ".join(str(c) for c in codes)
        code = outcome.code
        provoked = signal_sent is not None and (
            code == -signal_sent or (signal_sent in (signal.SIGINT, signal.SIGTERM)
                                     and code in (EXIT_INTERRUPTED, 128 + signal_sent)))
        if outcome.timed_out:
            self.fail("timeouts", outcome, expected, "TIMEOUT")
        elif (code < 0 or code >= 128) and not provoked:
            self.fail("crashes", outcome, expected, "CRASH" + (f" ({signal_name(-code)})"
                                                               if code < 0 else ""))
        elif code not in codes and not (provoked and signal_sent is not None):
            self.fail("wrong exit codes", outcome, expected, "WRONG EXIT CODE")
        elif code in one_line_codes and len(outcome.error_lines()) != 1:
            self.fail("multi-line errors", outcome, expected,
                      f"MULTI-LINE ERROR ({len(outcome.error_lines())} error lines)")
        elif (names is not None and code in one_line_codes
              and not re.search(names, " ".join(outcome.error_lines()))):
            self.fail("bad results", outcome, f"{expected}, the message naming /{names}/",
                      "MESSAGE DOES NOT NAME IT")
        else:
            return True
        return False

    def bad(self, outcome, expected, problem):
        self.fail("bad results", outcome, expected, problem)

    def summary(self):
        counts = ", ".join(f"{self.counts[c]} {c}" for c in COUNTERS)
        return f"{self.name}: {self.commands} commands, {counts}"

    def failed(self):
        return any(self.counts.values())


# =================================================================================================
# Scenario files: generation, cost estimate and the answer's sanity
# =================================================================================================

def ring_cells(center, radius, width):
    r0, c0 = center
    return [(r, c) for r in range(r0 - radius - width + 1, r0 + radius + width)
            for c in range(c0 - radius - width + 1, c0 + radius + width)
            if radius <= max(abs(r - r0), abs(c - c0)) <= radius + width - 1]


def territory_of(adversary):
    territory = adversary["territory"]
    if "cells" in territory:
        return [tuple(cell) for cell in territory["cells"]]
    ring = territory["ring"]
    return ring_cells(ring["center"], ring.get("radius", 1), ring.get("width", 1))


def model_size(scenario):
    """(states, transitions, steps) of the exact model as README "Limits of the exact model"
    counts them; transitions take a random adversary's worst case (4 outcomes, 2 on a thin ring)."""
    states = scenario["size"] ** 2 * 2 ** len(scenario["rewards"])
    outcomes = 1
    for adversary in scenario["adversaries"]:
        states *= len(territory_of(adversary))
        if adversary["movement"] == "random":
            ring = adversary["territory"].get("ring")
            outcomes *= 2 if ring is not None and ring.get("width", 1) == 1 else 4
    steps = scenario.get("step_cap") or 1
    return states, states * 4 * outcomes, steps


def cost_class(scenario, mode):
    states, transitions, steps = model_size(scenario)
    medium_states, medium_transitions = MEDIUM[mode]
    if states * steps <= SMALL_STATES and transitions * steps <= SMALL_TRANSITIONS:
        return "small"
    if states * steps <= medium_states and transitions * steps <= medium_transitions:
        return "medium"
    if states >= HUGE_STATES:
        return "huge"
    return "between"


def return_bound(scenario):
    """(the most any game can score, the most a game that does not succeed can score)."""
    scheme = dict(DEFAULT_SCHEME, **(scenario.get("scheme") or {}))
    collected = sum(r.get("value", scheme["reward"]) for r in scenario["rewards"])
    return (collected + max(0, scheme["exit"], scheme["capture"]),
            collected + max(0, scheme["capture"]))


def neighbours(cell, size):
    r, c = cell
    return [(r + dr, c + dc) for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1))
            if 0 <= r + dr < size and 0 <= c + dc < size]


def tour_length(start, rewards, exits):
    """A nearest-neighbour tour's length: start, every reward, then the nearest exit (an upper
    bound on the shortest one, so a step cap at least this long is reachable)."""
    def distance(a, b):
        return abs(a[0] - b[0]) + abs(a[1] - b[1])
    here, left, length = start, list(rewards), 0
    while left:
        nearest = min(left, key=lambda cell: distance(here, cell))
        length += distance(here, nearest)
        here = nearest
        left.remove(nearest)
    return length + min(distance(here, e) for e in exits) + 2  # +2: an exit on the start


def random_territory(rng, size, free):
    """A territory inside the free cells: a ring (a band when width > 1), a rectangle's border
    (a loop) or a random path. Returns (territory JSON, cells, is a simple loop) or None."""
    kind = rng.choice(["ring", "ring", "loop", "path"])
    if kind == "ring":
        radius, width = rng.choice([1, 1, 1, 2]), rng.choice([1, 1, 2])
        reach = radius + width - 1
        if size < 2 * reach + 1:
            return None
        center = (rng.randint(reach, size - 1 - reach), rng.randint(reach, size - 1 - reach))
        cells = ring_cells(center, radius, width)
        if not all(cell in free for cell in cells):
            return None
        ring = {"center": list(center)}
        if radius != 1 or rng.random() < 0.3:
            ring["radius"] = radius
        if width != 1 or rng.random() < 0.3:
            ring["width"] = width
        return {"ring": ring}, cells, width == 1
    if kind == "loop":
        # a 2x2 block or a border at least 3 wide each way: a simple loop (a 2x3 border is not)
        height, wide = rng.choice([(2, 2), (3, 3), (3, 4), (4, 3), (4, 4), (3, 5)])
        if height > size or wide > size:
            return None
        top, left = rng.randint(0, size - height), rng.randint(0, size - wide)
        cells = ([(top, left + j) for j in range(wide)]
                 + [(top + i, left + wide - 1) for i in range(1, height)]
                 + [(top + height - 1, left + j) for j in range(wide - 2, -1, -1)]
                 + [(top + i, left) for i in range(height - 2, 0, -1)])
        if not all(cell in free for cell in cells):
            return None
        return {"cells": [list(c) for c in cells]}, cells, True
    # a path: a self-avoiding random walk of 2..6 cells
    if not free:
        return None
    here = rng.choice(sorted(free))
    cells = [here]
    for _ in range(rng.randint(1, 5)):
        steps = [n for n in neighbours(here, size) if n in free and n not in cells]
        if not steps:
            break
        here = rng.choice(steps)
        cells.append(here)
    if len(cells) < 2:
        return None
    return {"cells": [list(c) for c in cells]}, cells, False


def generate_scenario(rng, name, size, rewards, adversaries, step_cap=True):
    """A valid scenario with up to `rewards` rewards and `adversaries` adversaries on a size x size
    grid (fewer when they do not fit)."""
    for attempt in range(200):
        n_adversaries = adversaries if attempt < 100 else rng.randint(0, adversaries)
        n_rewards = rewards if attempt < 150 else rng.randint(0, rewards)
        scenario = try_scenario(rng, name, size, n_rewards, n_adversaries, step_cap)
        if scenario is not None:
            return scenario
    return try_scenario(rng, name, size, 0, 0, False)


def try_scenario(rng, name, size, n_rewards, n_adversaries, with_step_cap):
    cells = [(r, c) for r in range(size) for c in range(size)]
    start = rng.choice(cells)
    periphery = size >= 4 and rng.random() < 0.25
    if periphery:
        exits = [cell for cell in cells if min(cell) == 0 or max(cell) == size - 1]
    else:
        exits = rng.sample([cell for cell in cells if cell != start], rng.randint(1, min(3, size)))
    free = set(cells) - {start} - set(exits)
    adversary_list = []
    for _ in range(n_adversaries):
        made = random_territory(rng, size, free)
        if made is None:
            return None
        territory, territory_cells, loop = made
        free -= set(territory_cells)
        movement = rng.choice(["clockwise", "counterclockwise", "random"]) if loop else "random"
        adversary_list.append({"start": list(rng.choice(territory_cells)), "territory": territory,
                               "movement": movement})
    if len(free) < n_rewards:
        return None
    reward_cells = rng.sample(sorted(free), n_rewards)
    reward_list = []
    for cell in reward_cells:
        reward = {"cell": list(cell)}
        value = rng.choice([None, None, 1, 50, 200, 999])
        if value is not None:
            reward["value"] = value
        reward_list.append(reward)
    scenario = {"name": name, "size": size, "start": list(start),
                "exits": "periphery" if periphery else [list(e) for e in exits],
                "rewards": reward_list, "adversaries": adversary_list}
    if rng.random() < 0.3:
        scenario["description"] = rng.choice(["generated", "", "évacuation ✓ \"quoted\""])
    if rng.random() < 0.5:
        scheme = {}
        for key, values in (("step", [-1, -2, -10]), ("reward", [1, 200, 500]),
                            ("capture", [-1000, -1, 0, 50]), ("exit", [100, 0, -5, 1000])):
            if rng.random() < 0.6:
                scheme[key] = rng.choice(values)
        step = scheme.get("step", DEFAULT_SCHEME["step"])
        if scheme.get("exit", DEFAULT_SCHEME["exit"]) < step:  # an exit must pay at least a step
            scheme["exit"] = step
        scenario["scheme"] = scheme
    if with_step_cap and rng.random() < 0.25:
        scenario["step_cap"] = tour_length(start, reward_cells, exits) + rng.randint(0, 2 * size)
    elif rng.random() < 0.1:
        scenario["step_cap"] = None
    return scenario


def shrink_to_solvable(scenario, mode):
    """Between cheap and surely refused: drop the step cap, then rewards, then adversaries (a
    step cap stays reachable with fewer rewards) until the exact model is cheap to solve."""
    if cost_class(scenario, mode) == "between":
        scenario.pop("step_cap", None)
    while cost_class(scenario, mode) == "between" and scenario["rewards"]:
        scenario["rewards"].pop()
    while cost_class(scenario, mode) == "between" and scenario["adversaries"]:
        scenario["adversaries"].pop()


def huge_scenario(rng, name):
    """A valid scenario far beyond the exact model's limit on any machine: the largest grid, the
    most rewards and adversaries, wide bands."""
    best = None
    for _ in range(50):
        scenario = generate_scenario(rng, name, SIZE_MAX, MAX_REWARDS, MAX_ADVERSARIES, False)
        if model_size(scenario)[0] >= HUGE_STATES:
            return scenario
        best = scenario
    return best


def check_answer(category, outcome, scenario, command):
    """The sanity of an exit-0 answer: one JSON document per line, finite numbers, a return no game
    can beat, and a success probability that agrees with the return."""
    best, best_without_exit = return_bound(scenario)
    slack = 1e-6 * max(1.0, abs(best))
    try:
        documents = [json_strict(line) for line in outcome.stdout.decode("utf-8").splitlines()
                     if line.strip()]
    except ValueError as error:
        category.bad(outcome, "exit 0 with JSON on stdout", f"OUTPUT IS NOT JSON ({error})")
        return
    if not documents:
        category.bad(outcome, "exit 0 with JSON on stdout", "NO OUTPUT")
        return
    for document in documents:
        if command == "optimum":
            value, probability = document.get("expected_return"), document.get("success_probability")
            returns = {"expected_return": value}
        elif command == "run-optimum":
            value, probability = document.get("exact_optimum"), document.get("success_probability")
            returns = {"exact_optimum": value, "reward": document.get("reward")}
        else:
            game = document.get("game") or {}
            value, probability = None, None
            returns = {"game.total_reward": game.get("total_reward")}
        for key, number in returns.items():
            if not finite_number(number):
                category.bad(outcome, f"{key} a finite number",
                             f"INSANE ANSWER ({key} = {number!r})")
                return
            if number > best + slack:
                category.bad(outcome, f"{key} <= {best} (every reward + the best ending)",
                             f"INSANE ANSWER ({key} = {number!r})")
                return
        if probability is not None:
            # (a sum of probabilities may end an ulp above 1: 1e-9 of slack)
            if not finite_number(probability) or not -1e-9 <= probability <= 1 + 1e-9:
                category.bad(outcome, "success_probability in [0, 1]",
                             f"INSANE ANSWER (success_probability = {probability!r})")
                return
            if probability == 0 and value > best_without_exit + slack:
                category.bad(outcome, f"success probability 0 only with a return <= "
                             f"{best_without_exit}", f"INSANE ANSWER (return {value!r} with "
                             "success_probability 0)")
                return


# ---- Mutations of a valid scenario: every field, each made invalid ------------------------------

MUTATION_BASE = {
    "name": "base", "description": "mutation base", "size": 6, "start": [0, 0], "exits": [[5, 5]],
    "rewards": [{"cell": [0, 4], "value": 200}, {"cell": [4, 0]}],
    "adversaries": [
        {"start": [1, 1], "territory": {"ring": {"center": [2, 2], "radius": 1, "width": 1}},
         "movement": "clockwise"},
        {"start": [4, 2], "territory": {"cells": [[4, 2], [4, 3], [5, 3], [5, 2]]},
         "movement": "random"}],
    "scheme": {"step": -1, "reward": 200, "capture": -1000, "exit": 100},
    "step_cap": None}
S = MUTATION_BASE["size"]

# Values of the wrong type or out of range, by what the field holds.
BAD_INTEGERS = ["5", 5.5, True, None, [], {}, 2**31, 2**63 - 1, 2**63, 2**64, 10**30, -2**31 - 1,
                -2**63, -2**64, 1e3]
BAD_CELLS = ["a", 5, None, {}, [], [0], [0, 0, 0], [-1, 0], [0, -1], [S, 0], [0, S], ["0", 0],
             [0.5, 0], [True, 0], [None, 0], [2**31, 0], [0, 2**31], [2**63, 0], [2**64, 0],
             [INT32_MAX, INT32_MAX], [INT32_MIN, 0], [-2**63, 0]]


def set_path(document, path, value):
    node = document
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def delete_path(document, path):
    node = document
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]


def path_label(path):
    text = ""
    for key in path:
        text += f"[{key}]" if isinstance(key, int) else ("." if text else "") + key
    return text


def field_mutations():
    """(label, scenario dict or raw bytes, regex the error must name) for every field."""
    out = []

    def with_value(path, value, names=None):
        document = json.loads(json.dumps(MUTATION_BASE))
        set_path(document, path, value)
        leaf = [k for k in path if isinstance(k, str)][-1]
        out.append((f"{path_label(path)} = {json.dumps(value)[:60]}", document,
                    names or re.escape(leaf)))

    def without(path):
        document = json.loads(json.dumps(MUTATION_BASE))
        delete_path(document, path)
        out.append((f"{path_label(path)} missing", document, re.escape(path[-1])))

    for field in ("name", "size", "start", "exits", "rewards", "adversaries"):
        without((field,))
    without(("rewards", 0, "cell"))
    without(("adversaries", 0, "start"))
    without(("adversaries", 0, "territory"))
    without(("adversaries", 0, "movement"))
    without(("adversaries", 0, "territory", "ring", "center"))
    for path, value in ((("bogus",), 1), (("rewards", 0, "bogus"), 1),
                        (("adversaries", 0, "bogus"), 1), (("adversaries", 0, "territory", "bogus"), 1),
                        (("adversaries", 0, "territory", "ring", "bogus"), 1),
                        (("scheme", "bogus"), 1)):
        with_value(path, value, "bogus")
    for value in (5, None, [], {}, True):
        with_value(("name",), value)
    for value in (5, [], {}):  # (null for an optional field may mean "absent": not probed)
        with_value(("description",), value)
    for value in BAD_INTEGERS + [-1, 0, 1, SIZE_MIN - 1, SIZE_MAX + 1, INT32_MAX, INT32_MIN, 5.0]:
        if value == 5.0 and isinstance(value, float):
            continue  # 5.0 may be read as the integer 5 (JSON does not tell them apart): no check
        with_value(("size",), value)
    for value in BAD_CELLS:
        with_value(("start",), value)
    with_value(("start",), [1, 1], "start|adversaries")   # on an adversary's start
    with_value(("start",), [0, 4], "start|rewards")       # on a reward
    for value in ([], "border", "", "PERIPHERY", 5, None, {}, [[S, S]], [[-1, 0]], [[0]], [5],
                  [[5, 5], [5, 5]], [[INT32_MAX, 0]], [[2**63, 0]]):
        with_value(("exits",), value)
    with_value(("exits",), [[1, 2]], "exits|territory|adversaries")  # in a territory
    for value in BAD_CELLS[:12] + [[2**31, 0], [INT32_MAX, INT32_MAX]]:
        with_value(("rewards", 0, "cell"), value)
    with_value(("rewards", 0, "cell"), [0, 0], "rewards|start")          # on the start
    with_value(("rewards", 0, "cell"), [5, 5], "rewards|exit")           # on an exit
    with_value(("rewards", 0, "cell"), [4, 0], "rewards|cell")           # twice
    with_value(("rewards", 0, "cell"), [1, 2], "rewards|territory|adversaries")  # on a ring cell
    for value in (0, -1, INT32_MIN, "200", 1.5, None, True, [], 2**31, 2**63, 2**64):
        with_value(("rewards", 0, "value"), value)
    for value in ({}, None, 5, "x", [5], [{}]):
        with_value(("rewards",), value)
    side = next(n for n in range(SIZE_MIN, SIZE_MAX + 1) if n * n >= MAX_REWARDS + 3)
    too_many = {"name": "too-many-rewards", "size": side, "start": [0, 0],
                "exits": [[side - 1, side - 1]], "adversaries": [],
                "rewards": [{"cell": [r, c]} for r in range(side) for c in range(side)
                            if (r, c) not in ((0, 0), (side - 1, side - 1))][:MAX_REWARDS + 1]}
    out.append((f"{MAX_REWARDS + 1} rewards (one more than allowed)", too_many, "rewards"))
    for value in ({}, None, 5, "x", [5], [{}]):
        with_value(("adversaries",), value)
    for value in ("diagonal", "", "Clockwise", 5, None, []):
        with_value(("adversaries", 0, "movement"), value)
    set_movement = json.loads(json.dumps(MUTATION_BASE))
    set_movement["adversaries"][1]["territory"]["cells"] = [[4, 2], [4, 3], [4, 4]]
    set_movement["adversaries"][1]["start"] = [4, 2]
    set_movement["adversaries"][1]["movement"] = "clockwise"
    out.append(("adversaries[1]: clockwise on a path that is no loop", set_movement,
                "adversaries\\[1\\]|loop|clockwise"))
    for value in BAD_CELLS[:12] + [[0, 0], [2, 2], [5, 5]]:
        with_value(("adversaries", 0, "start"), value,
                   "start|territory|adversaries")
    for value in ({}, None, 5, "ring", [], {"cells": [[1, 1], [1, 2]], "ring": {"center": [2, 2]}}):
        with_value(("adversaries", 0, "territory"), value, "territory")
    for value in ([], [[4, 2]], [[4, 2], [5, 5]], [[4, 2], [4, 2]], [[4, 2], [S, 2]],
                  [[4, 2], [-1, 2]], "x", [[4, 2], [4, 3], [2**31, 3]], [[4, 2], [1, 4]]):
        with_value(("adversaries", 1, "territory", "cells"), value, "cells|territory|start")
    for value in BAD_CELLS[:10] + [[2147483646, 2], [2, 2147483646], [INT32_MIN, 2], [2**31, 2],
                                   [INT32_MAX - 1, INT32_MAX - 1], [S, S], [0, 0]]:
        with_value(("adversaries", 0, "territory", "ring", "center"), value,
                   "center|ring|territory|start|adversaries")
    for key in ("radius", "width"):
        for value in (0, -1, INT32_MAX, 2**31, INT32_MIN, 1.5, "1", [], 100, 2**63):
            with_value(("adversaries", 0, "territory", "ring", key), value,
                       f"{key}|ring|territory|start|adversaries")
    out.append((f"{MAX_ADVERSARIES + 1} adversaries (one more than allowed)",
                adversary_column(MAX_ADVERSARIES + 1), "adversaries"))
    for value in (0, 1, INT32_MIN - 1, 2**63, 18446744073709551614, "a", 1.5, [], True):
        with_value(("scheme", "step"), value, "step")
    for key in ("reward", "capture", "exit"):
        for value in ("a", 1.5, [], 2**31, INT32_MIN - 1, 2**63):
            with_value(("scheme", key), value, key)
    with_value(("rewards", 0, "value"), VALUE_LIMIT + 1, "value")
    for key in ("step", "reward", "capture", "exit"):
        with_value(("scheme", key), -VALUE_LIMIT - 1, key)
        if key != "step":
            with_value(("scheme", key), VALUE_LIMIT + 1, key)
    with_value(("scheme", "reward"), 0, "reward|value")  # the second reward has no value of its own
    with_value(("scheme", "exit"), -2, "exit")  # below the step's -1: wandering would beat leaving
    for value in (5, "x", []):
        with_value(("scheme",), value, "scheme")
    for value in (0, -1, 1, 1.5, "5", True, [], 2**31, 2**63, INT32_MIN):
        with_value(("step_cap",), value, "step_cap")
    return out


def adversary_column(count):
    """count adversaries, each on its own two cells of column 6 and 7, on a grid big enough."""
    size = max(12, 2 * count + 2)
    return {"name": f"{count}-adversaries", "size": size, "start": [0, 0],
            "exits": [[size - 1, size - 1]], "rewards": [{"cell": [0, 4]}, {"cell": [4, 0]}],
            "adversaries": [{"start": [2 * i, 6], "territory": {"cells": [[2 * i, 6], [2 * i, 7]]},
                             "movement": "random"} for i in range(count)]}


EXTREMES = [  # (label, {field path: value}) applied to MUTATION_BASE
    ("reward value 2147483647", {("rewards", 0, "value"): INT32_MAX}),
    ("exit 2147483647", {("scheme", "exit"): INT32_MAX}),
    ("reward value and exit 2147483647", {("rewards", 0, "value"): INT32_MAX,
                                          ("scheme", "exit"): INT32_MAX}),
    ("every reward 2147483647", {("rewards", 0, "value"): INT32_MAX, ("scheme", "reward"): INT32_MAX}),
    ("every reward and exit 2147483647", {("rewards", 0, "value"): INT32_MAX,
                                          ("scheme", "reward"): INT32_MAX, ("scheme", "exit"): INT32_MAX}),
    ("capture 2147483647", {("scheme", "capture"): INT32_MAX}),
    ("capture -2147483648", {("scheme", "capture"): INT32_MIN}),
    ("step -2147483648", {("scheme", "step"): INT32_MIN}),
    ("step -2147483648, exit 2147483647", {("scheme", "step"): INT32_MIN, ("scheme", "exit"): INT32_MAX}),
    ("exit -2147483648", {("scheme", "exit"): INT32_MIN}),
    ("reward value 1, step -2147483648", {("rewards", 0, "value"): 1, ("scheme", "step"): INT32_MIN}),
    (f"reward value {VALUE_LIMIT} (the largest)", {("rewards", 0, "value"): VALUE_LIMIT}),
    (f"every reward and exit {VALUE_LIMIT}", {("rewards", 0, "value"): VALUE_LIMIT,
                                            ("scheme", "reward"): VALUE_LIMIT,
                                            ("scheme", "exit"): VALUE_LIMIT}),
    (f"capture {VALUE_LIMIT}", {("scheme", "capture"): VALUE_LIMIT}),
    (f"capture -{VALUE_LIMIT}", {("scheme", "capture"): -VALUE_LIMIT}),
    (f"step -{VALUE_LIMIT}, exit {VALUE_LIMIT}", {("scheme", "step"): -VALUE_LIMIT,
                                                ("scheme", "exit"): VALUE_LIMIT}),
    (f"exit -{VALUE_LIMIT}", {("scheme", "exit"): -VALUE_LIMIT}),
    ("step_cap 2147483647", {("step_cap",): INT32_MAX}),
    ("step_cap 100000000", {("step_cap",): 100_000_000}),
    ("step_cap 10000", {("step_cap",): 10_000}),
]


def extreme_mutations():
    """Valid scenarios with extreme values: refused at parse time (exit 2) or a finite, sane answer."""
    out = []
    for label, changes in EXTREMES:
        document = json.loads(json.dumps(MUTATION_BASE))
        for path, value in changes.items():
            set_path(document, path, value)
        out.append((label, document))
    return out


def raw_mutations(full):
    """(label, bytes, regex the error must name or None): files that are no valid scenario JSON."""
    base = json.dumps(MUTATION_BASE).encode()
    body = base[1:-1]
    deep = 100_000
    out = [
        ("an empty file", b"", None),
        ("whitespace only", b" \n\t\n", None),
        ("null", b"null", None), ("an array", b"[]", None), ("a number", b"5", None),
        ("a string", b'"scenario"', None),
        ("not JSON", b"size = 5\n", None),
        ("a UTF-8 BOM only", b"\xef\xbb\xbf", None),
        ("a UTF-16 BOM, then a valid scenario", b"\xff\xfe" + base.decode().encode("utf-16-le"), None),
        ("a NUL byte first", b"\x00" + base, "NUL"),
        ("a NUL byte in the middle", base[:20] + b"\x00" + base[20:], "NUL"),
        ("a NUL byte last", base + b"\x00", "NUL"),
        ("a NUL byte inside the name", base.replace(b'"base"', b'"ba\x00se"', 1), "NUL"),
        ("invalid UTF-8 in the name", base.replace(b'"base"', b'"ba\xff\xfese"', 1), None),
        ("a raw newline inside the name", base.replace(b'"base"', b'"ba\nse"', 1), None),
        ("trailing garbage", base + b" x", None),
        ("two objects", base + base, None),
        ("a trailing comma", b"{" + body + b",}", None),
        ("a comment", b"// scenario\n" + base, None),
        ("single quotes", base.replace(b'"', b"'"), None),
        ("size NaN", base.replace(b'"size": 6', b'"size": NaN'), None),
        ("size Infinity", base.replace(b'"size": 6', b'"size": Infinity'), None),
        ("size 1e999", base.replace(b'"size": 6', b'"size": 1e999'), None),
        ("size -0", base.replace(b'"size": 6', b'"size": -0'), "size"),
        ("size 6 written 0006", base.replace(b'"size": 6', b'"size": 0006'), None),
        ("size with 400 digits", base.replace(b'"size": 6', b'"size": ' + b"9" * 400), None),
        ("duplicate key size", b"{" + body + b', "size": 5}', "size"),
        ("duplicate key name", b"{" + body + b', "name": "other"}', "name"),
        ("duplicate key scheme.step", base.replace(b'"step": -1', b'"step": -1, "step": -2'), "step"),
        ("duplicate key territory.cells",
         base.replace(b'"cells": [', b'"cells": [[4, 2], [4, 3]], "cells": [', 1), "cells"),
        (f"a value nested {NESTING_LIMIT + 1} deep (description)",
         base.replace(b'"mutation base"', b"[" * (NESTING_LIMIT + 1) + b"]" * (NESTING_LIMIT + 1), 1),
         None),
        (f"a value nested {deep} deep (name)",
         base.replace(b'"base"', b"[" * deep + b"]" * deep, 1), None),
        (f"an array nested {deep} deep (the whole file)", b"[" * deep + b"]" * deep, None),
        (f"an unterminated array nested {deep} deep", b"[" * deep, None),
        (f"an object nested {deep} deep (unknown field)",
         b"{" + body + b', "bogus": ' + b'{"a":' * deep + b"1" + b"}" * deep + b"}", None),
        ("a file just over 16 MiB (whitespace)",
         base + b" " * (INPUT_LIMIT_BYTES + 1 - len(base)), "16 MiB|limit|long"),
    ]
    for size in (INT32_MAX, 2**31, 4294967298, 10**9, 65536, 2**63 - 1, 2**64 + 3):
        out.append((f'size {size} with "exits": "periphery"',
                    json.dumps({"name": "x", "size": size, "start": [0, 0], "exits": "periphery",
                                "rewards": [], "adversaries": []}).encode(), "size"))
    out.append(('ring center [2147483646, 2]',
                json.dumps({"name": "x", "size": 5, "start": [0, 0], "exits": [[4, 4]],
                            "rewards": [], "adversaries": [
                                {"start": [1, 1], "territory": {"ring": {"center": [2147483646, 2]}},
                                 "movement": "random"}]}).encode(),
                "center|ring|territory|start|adversaries"))
    out.append(("ring center [2147483646, 2147483646] on a 32x32 grid",
                json.dumps({"name": "x", "size": SIZE_MAX, "start": [0, 0], "exits": "periphery",
                            "rewards": [], "adversaries": [
                                {"start": [1, 1], "territory": {"ring": {"center": [INT32_MAX - 1, INT32_MAX - 1],
                                                                         "radius": INT32_MAX, "width": INT32_MAX}},
                                 "movement": "random"}]}).encode(), None))
    for cut in (1, 10, len(base) // 2, len(base) - 1):
        out.append((f"truncated after {cut} bytes", base[:cut], None))
    if not full:
        keep = ("an empty file", "a UTF-8 BOM only", "a NUL byte in the middle", "not JSON",
                "two objects", "duplicate key size", f"a value nested {deep}",
                f"an array nested {deep}", "a file just over 16 MiB", "size NaN",
                f'size {INT32_MAX} with', f"size {2**31} with", "ring center [2147483646, 2]",
                "truncated after 10 bytes", "invalid UTF-8", "size 1e999", "duplicate key scheme",
                f"a value nested {NESTING_LIMIT + 1}",
                "a trailing comma")
        out = [m for m in out if m[0].startswith(keep)]
    return out


EVIL_VALUES = [None, True, "x", "", 0, -1, 1.5, 2**31, INT32_MAX, INT32_MIN, 2**63, 2**64, 1e300,
               [], {}, [0], [0, 0, 0], [-1, -1], [[0, 0]], {"cell": [0, 0]}]


def random_mutant(rng, scenario):
    """One random mutation of a valid scenario: a node replaced, deleted or added, a list item
    doubled, or bytes flipped, cut or inserted. May be valid or not."""
    document = json.loads(json.dumps(scenario))
    nodes = []  # (container, key)
    def walk(node):
        if isinstance(node, dict):
            for key in node:
                nodes.append((node, key))
                walk(node[key])
        elif isinstance(node, list):
            for index in range(len(node)):
                nodes.append((node, index))
                walk(node[index])
    walk(document)
    operation = rng.choice(["replace", "replace", "replace", "delete", "add", "double", "bytes"])
    container, key = rng.choice(nodes) if nodes else (document, "name")
    if operation == "replace":
        container[key] = rng.choice(EVIL_VALUES)
    elif operation == "delete":
        del container[key]
    elif operation == "add":
        target = container[key] if isinstance(container[key], dict) else document
        target[rng.choice(["bogus", "cell", "value", "size", "ring", "cells"])] = rng.choice(EVIL_VALUES)
    elif operation == "double" and isinstance(container[key], list) and container[key]:
        container[key].append(json.loads(json.dumps(rng.choice(container[key]))))
    text = json.dumps(document).encode()
    if operation == "bytes":
        text = bytearray(text)
        for _ in range(rng.randint(1, 3)):
            position = rng.randrange(len(text))
            action = rng.choice(["flip", "cut", "insert"])
            if action == "flip":
                text[position] = rng.choice(b'0123456789-.,:{}[]" \x00\xffe')
            elif action == "cut":
                del text[position:position + rng.randint(1, 8)]
            else:
                text[position:position] = rng.choice([b"9", b"99999999999", b",", b"-", b'"', b"[", b"}"])
        return f"random mutant ({operation})", bytes(text)
    return f"random mutant ({operation} {key!r})", text


# =================================================================================================
# The suite
# =================================================================================================

class Stopping(Exception):
    """The suite is being stopped (Ctrl-C, SIGTERM): start no more commands."""


class Suite:
    def __init__(self, args):
        self.casevac = os.path.realpath(args.casevac)
        self.assets = os.path.realpath(args.assets)
        self.mode = "full" if args.full else "quick"
        self.full = args.full
        self.jobs = max(1, args.jobs)
        self.seed = args.seed
        self.timeout = args.timeout
        self.max_listed = args.max_listed
        self.env = dict(os.environ, CASEVAC_ASSETS=self.assets, LC_ALL="C.UTF-8")
        self.env.pop("CASEVAC_LIGHT_TESTS", None)
        if args.keep:
            self.work = os.path.realpath(args.keep)
            os.makedirs(self.work, exist_ok=True)
            if os.listdir(self.work):
                sys.exit(f"robustness.py: --keep {args.keep}: the directory is not empty")
        else:
            self.work = tempfile.mkdtemp(prefix="casevac-robustness-")
        self.keep = bool(args.keep)
        self.cleanups = []  # undo chattr +i and bind mounts before the work directory goes
        self.live = set()   # the commands started and maybe still running
        self.lock = threading.Lock()
        self.stopping = False
        self.paper5 = os.path.join(self.assets, "scenarios", "paper-5x5.json")

    def start(self, argv, **options):
        """subprocess.Popen, remembered until it ends, so that cleanup() can end it."""
        with self.lock:
            if self.stopping:
                raise Stopping()
            process = subprocess.Popen(argv, **options)
            self.live = {p for p in self.live if p.poll() is None} | {process}
        return process

    def show(self, argv):
        text = shlex.join(argv)
        return text.replace(shlex.quote(self.casevac), "casevac").replace(self.casevac, "casevac") \
                   .replace(self.work, "$W")

    def path(self, *parts):
        path = os.path.join(self.work, *parts)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        return path

    def sandbox(self, *parts):
        path = os.path.join(self.work, *parts)
        os.makedirs(path, exist_ok=True)
        return path

    def cleanup(self):
        with self.lock:
            self.stopping = True
            running = [p for p in self.live if p.poll() is None]
        for process in running:  # only the commands this suite started, by their pid
            process.kill()
        for undo in reversed(self.cleanups):
            try:
                undo()
            except Exception:
                pass
        if not self.keep:
            shutil.rmtree(self.work, ignore_errors=True)


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())
    return path


def snapshot(root):
    """Every entry under root: type, size, content digest (files) or target (links)."""
    import hashlib
    entries = {}
    for directory, subdirectories, files in os.walk(root):
        for name in subdirectories + files:
            path = os.path.join(directory, name)
            info = os.lstat(path)
            if stat.S_ISREG(info.st_mode):
                with open(path, "rb") as f:
                    digest = hashlib.sha256(f.read()).hexdigest()
                entries[os.path.relpath(path, root)] = ("file", info.st_size, digest)
            elif stat.S_ISLNK(info.st_mode):
                entries[os.path.relpath(path, root)] = ("link", os.readlink(path))
            else:
                entries[os.path.relpath(path, root)] = (stat.S_IFMT(info.st_mode),)
    return entries


def snapshot_changes(before, after):
    changes = []
    for name in sorted(set(before) | set(after)):
        if name not in before:
            changes.append(f"'{name}' appeared")
        elif name not in after:
            changes.append(f"'{name}' disappeared")
        elif before[name] != after[name]:
            changes.append(f"'{name}' changed")
    return changes


# ---- 1. scenarios -------------------------------------------------------------------------------

def check_scenarios(suite):
    """Generated valid scenarios across the size limits, and mutations of them that are invalid."""
    category = Category("scenarios", suite)
    rng = random.Random(suite.seed)
    cases = []

    def scenario_commands(path, small):
        commands = [("optimum", ["optimum", "--scenario", path, "--json"]),
                    ("run-optimum", ["run", "--scenario", path, "--method", "optimum", "--json"])]
        if small:
            for profile in ("improved", "reference"):
                commands.append(("online", ["run", "--scenario", path, "--method", "online",
                                            "--profile", profile, "--json"]))
        return commands

    def add(label, path, codes, small, names=None, scenario=None, online_codes=(0, 2)):
        """Run every command on one file: exit in codes (online runs: online_codes, which may
        refuse beyond the planner's own limit); on exit 0 with a known scenario, a sane answer."""
        for kind, args in scenario_commands(path, small):
            def case(kind=kind, args=args):
                outcome = category.command(args, note=label)
                accepted = online_codes if kind == "online" else codes
                if category.check(outcome, accepted, names=names if 0 not in accepted else None) \
                        and outcome.code == 0 and scenario is not None:
                    check_answer(category, outcome, scenario, kind)
            cases.append(case)

    # Valid scenarios across the limits: every grid size class x reward count x adversary count.
    sizes = [SIZE_MIN, SIZE_MIN + 1, 4, 5, SIZE_MAX - 1, SIZE_MAX]
    sizes += rng.sample(range(6, SIZE_MAX - 1), 2 if not suite.full else 8)
    reward_counts = [0, 1, rng.randint(2, MAX_REWARDS - 1), MAX_REWARDS]
    adversary_counts = [0, 1, rng.randint(1, MAX_ADVERSARIES), MAX_ADVERSARIES]
    combinations = [(s, r, a) for s in sizes for r, a in zip(reward_counts, adversary_counts)]
    extra = 12 if not suite.full else 300
    combinations += [(rng.randint(SIZE_MIN, 12), rng.randint(0, 6), rng.randint(0, MAX_ADVERSARIES))
                     for _ in range(extra)]
    generated, between = 0, 0
    for index, (size, rewards, adversaries) in enumerate(combinations):
        scenario = generate_scenario(rng, f"gen-{index}", size, rewards, adversaries)
        shrink_to_solvable(scenario, suite.mode)
        cost = cost_class(scenario, suite.mode)
        if cost == "between":
            between += 1
            continue
        path = write(suite.path("scenarios", "valid", f"gen-{index}.json"), json.dumps(scenario))
        label = (f"valid {size}x{size}, {len(scenario['rewards'])} rewards, "
                 f"{len(scenario['adversaries'])} adversaries, {cost}")
        add(label, path, (2,) if cost == "huge" else (0,),
            cost == "small" and size <= ONLINE_MAX_SIZE, scenario=scenario)
        generated += 1
    for index in range(2 if not suite.full else 10):  # far beyond the exact model's limit
        scenario = huge_scenario(rng, f"huge-{index}")
        path = write(suite.path("scenarios", "valid", f"huge-{index}.json"), json.dumps(scenario))
        add(f"valid, {model_size(scenario)[0]:.2e} states: refused as beyond the limit", path, (2,),
            False, names="states|limit")
    # The most rewards on the smallest grid that holds them, nothing else.
    side = next(s for s in range(SIZE_MIN, SIZE_MAX + 1) if s * s >= MAX_REWARDS + 2)
    most = {"name": "most-rewards", "size": side, "start": [0, 0], "exits": [[side - 1, side - 1]],
            "rewards": [{"cell": [r, c]} for r in range(side) for c in range(side)
                        if (r, c) not in ((0, 0), (side - 1, side - 1))][:MAX_REWARDS],
            "adversaries": []}
    cost = cost_class(most, "full")
    if cost in ("small", "medium", "huge"):
        add(f"valid, the most rewards ({MAX_REWARDS}) on {side}x{side}",
            write(suite.path("scenarios", "valid", "most-rewards.json"), json.dumps(most)),
            (2,) if cost == "huge" else (0,), False, scenario=most)
    column = adversary_column(MAX_ADVERSARIES)
    cost = cost_class(column, "full")
    if cost in ("small", "medium", "huge"):
        add(f"valid, the most adversaries ({MAX_ADVERSARIES})",
            write(suite.path("scenarios", "valid", "most-adversaries.json"), json.dumps(column)),
            (2,) if cost == "huge" else (0,), cost == "small", scenario=column)
    if between:
        category.notes.append(f"{between} generated scenarios skipped: their exact model is between "
                              "cheap to solve and surely beyond the limit")

    # Every field made invalid (each must be exit 2, naming the field).
    for index, (label, document, names) in enumerate(field_mutations()):
        path = write(suite.path("scenarios", "invalid", f"field-{index}.json"), json.dumps(document))
        add("invalid: " + label, path, (2,), True, names=names, online_codes=(2,))
    for index, (label, document) in enumerate(extreme_mutations()):
        path = write(suite.path("scenarios", "extreme", f"extreme-{index}.json"), json.dumps(document))
        add("extreme: " + label, path, (0, 2), True, scenario=document)
    for index, (label, data, names) in enumerate(raw_mutations(suite.full)):
        path = write(suite.path("scenarios", "raw", f"raw-{index}.json"), data)
        add("invalid: " + label, path, (2,), False, names=names)
    # A UTF-8 byte-order mark before a valid scenario is ignored, as JSON allows (README).
    bom = write(suite.path("scenarios", "valid", "bom.json"),
                b"\xef\xbb\xbf" + json.dumps(MUTATION_BASE).encode())
    add("valid: a UTF-8 BOM, then a valid scenario", bom, (0,), True, scenario=MUTATION_BASE)
    # Random mutations of small valid scenarios: valid or not, never a crash or a hang.
    bases = [generate_scenario(rng, f"mutant-base-{i}", rng.randint(SIZE_MIN, 8), rng.randint(0, 4),
                               rng.randint(0, 2)) for i in range(10)]
    bases = [b for b in bases if cost_class(b, "quick") == "small"]
    for index in range(30 if not suite.full else 1500):
        base = rng.choice(bases)
        label, data = random_mutant(rng, base)
        path = write(suite.path("scenarios", "mutants", f"mutant-{index}.json"), data)
        try:
            mutant = json.loads(data)
            sane = (isinstance(mutant, dict) and cost_class(mutant, "quick") == "small"
                    and return_bound(mutant) is not None)
        except Exception:
            mutant, sane = None, False
        add(label, path, (0, 2), sane, scenario=mutant if sane else None)

    category.notes.append(f"{generated} valid scenarios generated")
    category.run_cases(cases)
    return category


# ---- 2. flags -----------------------------------------------------------------------------------

INT_BAD = ["", " 5", "5 ", "0x10", "1e3", "-1", "+5", "5.5", "nan", "inf", "abc", "5x",
           "99999999999999999999", "2147483648", "4294967297", "9223372036854775808"]
SEED_BAD = ["", " 5", "5 ", "0x10", "1e3", "-1", "+5", "5.5", "nan", "inf", "abc",
            "18446744073709551616", "99999999999999999999999"]
SEED_VALID = ["0", "5", "18446744073709551615"]
FLOAT_BAD = ["", " 5", "5 ", "0x10", "nan", "inf", "-inf", "-1", "1e400", "abc", "5x"]
FLOAT_VALID = ["0", "5.5", "1e3", "100000"]
SHARD_BAD = ["", " 0/1", "0/1 ", "0x0/1", "1e0/1", "-1/2", "+0/1", "0.5/1", "nan", "0/0", "1/1",
             "0/", "/1", "0/1/2", "4294967296/4294967297", "0/1000001", "0/99999999999999999999"]
SHARD_VALID = ["0/1", "1/2", "999999/1000000"]
LIST_BAD = ["", " 10", "10 ", "0x10", "1e3", "-1", "+5", "5.5", "nan", "inf",
            "99999999999999999999", "2147483648"]
LIST_EITHER = ["10,,25", "10,", ",10"]  # empty items: refused or read as the list without them
TABLES_BAD = ["", "0", "10", " 1", "1 ", "0x1", "-1", "+1", "1.5", "nan", "99999999999999999999"]


def flag_table(suite, full):
    """(flag, command with {} for the value, bad values, valid values, values either way)."""
    S5 = suite.paper5
    run = ["run", "--scenario", S5]
    rep1 = ["replicate", "--tables", "1", "--trials", "1", "--quiet"]
    cmp1 = ["compare", "--scenario", S5, "--methods", "optimum", "--games", "1", "--quiet"]
    epochs_valid = ["1", "2"] + (["100000"] if full else [])  # (10^7, the maximum, takes minutes)
    return [
        ("--epochs", run + ["--method", "tabular", "--epochs", "{}"],
         INT_BAD + ["0", "10000001"], epochs_valid, ["05"]),
        ("--epochs", run + ["--method", "dqn", "--epochs", "{}"],
         INT_BAD + ["0", "10000001"], ["1"], []),
        ("--observations", run + ["--method", "online", "--observations", "{}"],
         INT_BAD, ["0", "1", "8"], []),
        ("--phi", run + ["--method", "online", "--phi", "{}"], FLOAT_BAD, FLOAT_VALID, ["+5"]),
        ("--seed", run + ["--method", "optimum", "--seed", "{}"], SEED_BAD, SEED_VALID, []),
        ("--estimate-seed", run + ["--method", "online", "--estimate-seed", "{}"], SEED_BAD,
         SEED_VALID, []),
        ("--trials", ["replicate", "--tables", "1", "--trials", "{}", "--quiet"],
         INT_BAD + ["0", "100001"], ["1"], []),
        ("--reps", ["replicate", "--tables", "3", "--reps", "{}", "--quiet"],
         INT_BAD + ["0", "100001"], ["1"], []),
        ("--seed", rep1 + ["--seed", "{}"], SEED_BAD, SEED_VALID, []),
        ("--jobs", rep1 + ["--jobs", "{}"], INT_BAD + ["0", "1025"], ["1", "2"], []),
        ("--shard", rep1 + ["--shard", "{}"], SHARD_BAD, SHARD_VALID, []),
        ("--observations", ["replicate", "--tables", "4", "--reps", "1", "--quiet",
                            "--observations", "{}"], LIST_BAD, ["10", "10,25"], ["0"] + LIST_EITHER),
        ("--tables", ["replicate", "--tables", "{}", "--trials", "1", "--reps", "1", "--quiet"],
         TABLES_BAD, ["1", "1,3"], ["1,", "1,,3"]),
        ("--games", ["compare", "--scenario", S5, "--methods", "optimum", "--games", "{}", "--quiet"],
         INT_BAD + ["0", "100001"], ["1"], []),
        ("--seed", cmp1 + ["--seed", "{}"], SEED_BAD, SEED_VALID, []),
        ("--jobs", cmp1 + ["--jobs", "{}"], INT_BAD + ["0", "1025"], ["1", "2"], []),
        ("--shard", cmp1 + ["--shard", "{}"], SHARD_BAD, SHARD_VALID, []),
    ]


def check_flags(suite):
    """Every numeric and input-path flag with bad spellings (exit 2, one line naming the flag) and
    valid edge values (exit 0); --jobs beyond the units; CASEVAC_ASSETS; stdout closed."""
    category = Category("flags", suite)
    cases = []

    def expect(args, codes, names=None, note="", **options):
        index = len(cases)
        def case():
            sandbox = suite.sandbox("flags", f"case-{index}")
            outcome = category.command(args, cwd=sandbox, note=note, **options)
            category.check(outcome, codes, names=names)
        cases.append(case)

    for flag, template, bad, valid, either in flag_table(suite, suite.full):
        for value in bad:
            args = [value if part == "{}" else part for part in template]
            expect(args, (2,), names=re.escape(flag))
        for value in valid:
            expect([value if part == "{}" else part for part in template], (0,))
        for value in either:
            expect([value if part == "{}" else part for part in template], (0, 2))

    # Input paths: empty, missing, a directory where a file is wanted and the other way round.
    missing = os.path.join(suite.work, "no-such-file.json")
    a_directory = suite.sandbox("flags", "a-directory")
    a_file = write(suite.path("flags", "a-file.txt"), "not a run directory\n")
    for flag, template in (
            ("--scenario", ["optimum", "--scenario", "{}", "--json"]),
            ("--scenario", ["run", "--scenario", "{}", "--method", "optimum"]),
            ("--scenario", ["compare", "--scenario", "{}", "--methods", "optimum", "--games", "1",
                            "--quiet"])):
        for value, names in (("", re.escape(flag)), (missing, f"{re.escape(flag)}|no-such-file"),
                             (a_directory, f"{re.escape(flag)}|a-directory")):
            expect([value if part == "{}" else part for part in template], (2,), names=names)
    for value in ("", missing, a_file):
        expect(["report", value], (2,))
        expect(["merge", "--out", "merged", value], (2,))

    # --jobs 1024 on a run of few units: at most one thread per unit. In 1 GiB of address space
    # 1024 threads' stacks cannot all start, so starting them shows as a failure.
    def jobs_case(args, units):
        def case():
            sandbox = suite.sandbox("flags", f"jobs-{units}")
            outcome, threads = run_counting_threads(category, args, sandbox)
            if category.check(outcome, (0, 2)) and threads > units + 4:
                category.bad(outcome, f"at most {units} worker threads ({units} units)",
                             f"STARTED {threads} THREADS")
        return case
    cases.append(jobs_case(["replicate", "--tables", "1", "--trials", "2", "--seed", "7",
                            "--jobs", "1024", "--quiet", "--out", "run"], 6))
    cases.append(jobs_case(["compare", "--scenario", suite.paper5, "--methods", "optimum",
                            "--games", "1", "--jobs", "1024", "--quiet", "--out", "run"], 1))

    # CASEVAC_ASSETS empty, missing or a file: exit 0 or 2 with one line, never a raw filesystem
    # error (exit 1). (--shard 999999/1000000 runs no unit: the assets are still read.)
    for value in ("", "/nonexistent-casevac-assets", a_file):
        env = dict(suite.env, CASEVAC_ASSETS=value)
        expect(["replicate", "--tables", "compare", "--quick", "--shard", "999999/1000000",
                "--quiet", "--out", "run"], (0, 2), note=f"CASEVAC_ASSETS={shlex.quote(value)}",
               env=env, timeout=max(suite.timeout, 120))

    # stdout closed (>&-) or full: a command that prints must fail (exit 1, one line).
    for args in (["optimum", "--scenario", suite.paper5],
                 ["optimum", "--scenario", suite.paper5, "--json"],
                 ["run", "--scenario", suite.paper5, "--method", "optimum"],
                 ["run", "--scenario", suite.paper5, "--method", "tabular", "--epochs", "5", "--json"],
                 ["replicate", "--tables", "1", "--trials", "1", "--quiet"],
                 ["compare", "--scenario", suite.paper5, "--methods", "optimum", "--games", "1",
                  "--quiet", "--json"],
                 ["--help"], ["run", "--help"]):
        expect(args, (1,), note="stdout closed", stdout_closed=True)
    for args in (["optimum", "--scenario", suite.paper5, "--json"],
                 ["run", "--scenario", suite.paper5, "--method", "optimum", "--json"]):
        def case(args=args):
            outcome = run_to_full(category, args, suite)
            category.check(outcome, (1,))
        cases.append(case)

    category.run_cases(cases)
    return category


def run_counting_threads(category, args, cwd):
    """Run a command in JOBS_TEST_MEMORY_MIB of address space, sampling its thread count."""
    suite = category.suite
    argv = ["prlimit", f"--as={JOBS_TEST_MEMORY_MIB * 1024 * 1024}", "--", suite.casevac] + args
    category.count_command()
    started = time.monotonic()
    process = suite.start(argv, cwd=cwd, env=suite.env, stdin=subprocess.DEVNULL,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    most = 0
    chunks = []
    reader = threading.Thread(target=lambda: chunks.append(process.stderr.read()))
    reader.start()
    timed_out = False
    while process.poll() is None:
        try:
            with open(f"/proc/{process.pid}/status") as f:
                for line in f:
                    if line.startswith("Threads:"):
                        most = max(most, int(line.split()[1]))
        except (OSError, ValueError):
            pass
        if time.monotonic() - started > suite.timeout:
            timed_out = True
            process.kill()
            break
        time.sleep(0.0005)
    process.wait()
    reader.join()
    shown = suite.show([suite.casevac] + args) + f"   [in {JOBS_TEST_MEMORY_MIB} MiB of address space]"
    outcome = Outcome(args, shown, process.returncode, b"", b"".join(chunks), timed_out,
                      time.monotonic() - started)
    category.timed(outcome)
    return outcome, most


def run_to_full(category, args, suite):
    """Run a command with stdout on /dev/full (every write fails with ENOSPC)."""
    category.count_command()
    started = time.monotonic()
    with open("/dev/full", "wb") as full:
        process = suite.start([suite.casevac] + args, cwd=suite.work, env=suite.env,
                                   stdin=subprocess.DEVNULL, stdout=full, stderr=subprocess.PIPE)
        _, stderr, timed_out = finish(process, suite.timeout)
    outcome = Outcome(args, suite.show([suite.casevac] + args) + "   [stdout on /dev/full]",
                      process.returncode, b"", stderr, timed_out, time.monotonic() - started)
    category.timed(outcome)
    return outcome


# ---- 3. outputs ---------------------------------------------------------------------------------

def make_read_only_directory(suite, path):
    """A directory nothing can be written into, even as root: chattr +i, else a read-only bind
    mount. Returns how, or None when neither works."""
    os.makedirs(path, exist_ok=True)
    if subprocess.run(["chattr", "+i", path], capture_output=True).returncode == 0:
        probe = os.path.join(path, ".probe")
        try:
            open(probe, "w").close()
            os.unlink(probe)
        except OSError:
            suite.cleanups.append(lambda: subprocess.run(["chattr", "-i", path], capture_output=True))
            return "chattr +i"
        subprocess.run(["chattr", "-i", path], capture_output=True)
    if subprocess.run(["mount", "--bind", "-o", "ro", path, path], capture_output=True).returncode == 0:
        suite.cleanups.append(lambda: subprocess.run(["umount", path], capture_output=True))
        try:
            open(os.path.join(path, ".probe"), "w").close()
        except OSError:
            return "a read-only bind mount"
    return None


def check_outputs(suite):
    """Special and clashing output paths: refused before anything is written (exit 2, nothing in
    the directory appears or changes), except /dev/null, which is allowed."""
    category = Category("outputs", suite)
    cases = []
    S5 = open(suite.paper5, "rb").read()

    def refused(label, args_of, codes=(2,), setup=None, extra_paths=()):
        """args_of(sandbox) -> args. The command runs in a fresh sandbox holding scenario.json;
        afterwards nothing in the sandbox (or extra_paths) may have appeared or changed."""
        index = len(cases)
        def case():
            sandbox = suite.sandbox("outputs", f"case-{index}")
            write(os.path.join(sandbox, "scenario.json"), S5)
            if setup:
                setup(sandbox)
            before = snapshot(sandbox)
            outside = {p: snapshot_or_stat(p) for p in extra_paths}
            outcome = category.command(args_of(sandbox), cwd=sandbox, note=label)
            if not category.check(outcome, codes) and 0 in codes:
                return
            # A command that should have been refused must not have written, whatever it exited.
            changes = snapshot_changes(before, snapshot(sandbox)) if 0 not in codes else []
            changes += [f"'{p}' changed" for p in extra_paths if snapshot_or_stat(p) != outside[p]]
            if changes:
                category.bad(outcome, "a refused command writes nothing" if 0 not in codes
                             else f"{', '.join(extra_paths)} left as it was",
                             "FILES CHANGED: " + ", ".join(changes[:6]))
        cases.append(case)

    run_tabular = ["run", "--scenario", "scenario.json", "--method", "tabular", "--epochs", "5"]
    run_dqn = ["run", "--scenario", "scenario.json", "--method", "dqn", "--epochs", "2"]
    run_online = ["run", "--scenario", "scenario.json", "--method", "online"]
    replicate = ["replicate", "--tables", "1", "--trials", "1", "--seed", "7", "--quiet"]
    compare = ["compare", "--scenario", "scenario.json", "--methods", "optimum", "--games", "1",
               "--quiet"]

    # The output is the input: refused before writing, the scenario unchanged byte for byte.
    refused("--trace is the --scenario file", lambda d: run_tabular + ["--trace", "scenario.json"])
    refused("--trace is the --scenario file, spelled ./x/../", lambda d: run_tabular + [
        "--trace", "./sub/../scenario.json"], setup=lambda d: os.makedirs(os.path.join(d, "sub")))
    refused("--trace is the --scenario file by its absolute path",
            lambda d: run_tabular + ["--trace", os.path.join(d, "scenario.json")])
    refused("--trace is a symbolic link to the --scenario file",
            lambda d: run_tabular + ["--trace", "link.json"],
            setup=lambda d: os.symlink("scenario.json", os.path.join(d, "link.json")))
    refused("--trace is a hard link to the --scenario file",
            lambda d: run_tabular + ["--trace", "hard.json"],
            setup=lambda d: os.link(os.path.join(d, "scenario.json"), os.path.join(d, "hard.json")))
    refused("--save-model is the --scenario file", lambda d: run_dqn + ["--save-model", "scenario.json"])
    refused("--trace and --save-model are one path",
            lambda d: run_dqn + ["--trace", "out.json", "--save-model", "out.json"])
    refused("--trace and --save-model are one existing file",
            lambda d: run_dqn + ["--trace", "out.json", "--save-model", "./out.json"],
            setup=lambda d: write(os.path.join(d, "out.json"), "{}\n"))
    # Empty output paths.
    refused('--trace ""', lambda d: run_tabular + ["--trace", ""])
    refused('--save-model ""', lambda d: run_dqn + ["--save-model", ""])
    refused('--dump-lp ""', lambda d: run_online + ["--dump-lp", ""])
    refused('replicate --out ""', lambda d: replicate + ["--out", ""])
    refused('compare --out ""', lambda d: compare + ["--out", ""])
    refused('merge --out ""', lambda d: ["merge", "--out", "", "shard"],
            setup=lambda d: os.makedirs(os.path.join(d, "shard")))
    # Into a directory (a file output naming a directory, a directory output naming a file).
    for flag, base in (("--trace", run_tabular), ("--save-model", run_dqn)):
        refused(f"{flag} is a directory", lambda d, flag=flag, base=base: base + [flag, "dir"],
                setup=lambda d: os.makedirs(os.path.join(d, "dir")))
        refused(f"{flag} is in a missing directory",
                lambda d, flag=flag, base=base: base + [flag, "missing/out.json"])
    refused("--dump-lp is a file", lambda d: run_online + ["--dump-lp", "scenario.json"])
    refused("replicate --out is a file", lambda d: replicate + ["--out", "scenario.json"])
    refused("compare --out is a file", lambda d: compare + ["--out", "scenario.json"])
    # /dev/null: allowed for files (and must stay /dev/null); not a directory.
    for flag, base in (("--trace", run_tabular), ("--save-model", run_dqn)):
        refused(f"{flag} /dev/null", lambda d, flag=flag, base=base: base + [flag, "/dev/null"],
                codes=(0,), extra_paths=("/dev/null",))
    refused("--dump-lp /dev/null", lambda d: run_online + ["--dump-lp", "/dev/null"],
            extra_paths=("/dev/null",))
    refused("replicate --out /dev/null", lambda d: replicate + ["--out", "/dev/null"],
            extra_paths=("/dev/null",))
    # A FIFO nobody reads: refused at once, no hang.
    for flag, base in (("--trace", run_tabular), ("--save-model", run_dqn),
                       ("--dump-lp", run_online), ("--out", replicate)):
        refused(f"{flag} is a FIFO nobody reads",
                lambda d, flag=flag, base=base: base + [flag, "fifo"],
                setup=lambda d: os.mkfifo(os.path.join(d, "fifo")))
    # A read-only directory (as root, permissions do not stop writes).
    read_only = os.path.join(suite.work, "outputs", "read-only")
    how = make_read_only_directory(suite, read_only)
    if how is None:
        category.notes.append("read-only directory cases skipped: neither chattr +i nor a "
                              "read-only bind mount works here")
    else:
        category.notes.append(f"read-only directory made with {how}")
        for label, args_of in (
                ("--trace into a read-only directory", lambda d: run_tabular + ["--trace", read_only + "/t.jsonl"]),
                ("--save-model into a read-only directory", lambda d: run_dqn + ["--save-model", read_only + "/m.json"]),
                ("--dump-lp, a new directory in a read-only one", lambda d: run_online + ["--dump-lp", read_only + "/lp"]),
                ("--dump-lp, a read-only directory", lambda d: run_online + ["--dump-lp", read_only]),
                ("replicate --out, a new directory in a read-only one", lambda d: replicate + ["--out", read_only + "/run"]),
                ("replicate --out, a read-only directory", lambda d: replicate + ["--out", read_only]),
                ("compare --out, a read-only directory", lambda d: compare + ["--out", read_only]),
                ("merge --out, a new directory in a read-only one",
                 lambda d: ["merge", "--out", read_only + "/merged", "shard"])):
            refused(label, args_of, extra_paths=(read_only,),
                    setup=lambda d: os.makedirs(os.path.join(d, "shard"), exist_ok=True))
    # /dev/full: a write error is one line (1: a system error, or 2).
    refused("--trace /dev/full", lambda d: run_tabular + ["--trace", "/dev/full"], codes=(1, 2))

    category.run_cases(cases)
    # Nothing may have replaced /dev/null or left temporary files beside it.
    leftovers = [name for name in os.listdir("/dev") if name.startswith(("null.", "full."))]
    if not stat.S_ISCHR(os.stat("/dev/null").st_mode) or leftovers:
        category.record("bad results", "/dev/null is no longer a character device or temporary "
                        f"files are left in /dev: {leftovers}")
    return category


def snapshot_or_stat(path):
    if os.path.isdir(path):
        return snapshot(path)
    info = os.stat(path)
    return (stat.S_IFMT(info.st_mode), info.st_rdev)


# ---- 4. interrupts ------------------------------------------------------------------------------

def kill_at(category, args, cwd, delay, sig):
    """Start a command, send it sig after delay seconds, and wait for it."""
    suite = category.suite
    category.count_command()
    started = time.monotonic()
    process = suite.start([suite.casevac] + args, cwd=cwd, env=suite.env,
                               stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE)
    if delay > 0:
        time.sleep(delay)
    try:
        process.send_signal(sig)
    except ProcessLookupError:
        pass
    _, stderr, timed_out = finish(process, suite.timeout)
    shown = suite.show([suite.casevac] + args) + \
        f"   [{signal.Signals(sig).name} after {delay * 1000:.1f} ms]"
    outcome = Outcome(args, shown, process.returncode, b"", stderr, timed_out,
                      time.monotonic() - started, signal_sent=sig)
    category.timed(outcome)
    return outcome


def measure(category, args, sandbox_of, runs=3):
    """The uninterrupted run (median wall time of a few, each in a fresh directory)."""
    times, outcomes = [], []
    for attempt in range(runs):
        sandbox = sandbox_of(f"uninterrupted-{attempt}")
        outcome = category.command(args, cwd=sandbox, note="uninterrupted")
        outcomes.append((outcome, sandbox))
        times.append(outcome.seconds)
    return sorted(times)[len(times) // 2], outcomes


def check_interrupts(suite):
    """Kills at evenly spaced moments of a run (SIGKILL and SIGTERM), then the same command again:
    it must succeed and leave the units of an uninterrupted run; a killed --trace run leaves no
    temporary file once the next run is done (at once after SIGTERM) and no partial trace."""
    category = Category("interrupts", suite)
    moments = 20 if not suite.full else 100
    # and, since a run writes its manifest in its first milliseconds, a kill every 0.5 ms of the
    # first 10 ms (every 0.125 ms in full mode)
    early = [i * (0.0005 if not suite.full else 0.000125) for i in range(1, 21 if not suite.full else 81)]

    def kill_moments(duration):
        return sorted(set([duration * i / (moments - 1) for i in range(moments)]
                          + [t for t in early if t < duration]))
    signals = (signal.SIGKILL, signal.SIGTERM)
    commands = [
        ("replicate", ["replicate", "--tables", "1", "--trials", "2", "--seed", "7", "--out", "D",
                       "--quiet"]),
        ("compare", ["compare", "--scenario", suite.paper5, "--quick", "--methods", "tabular,online",
                     "--out", "D"]),
    ]
    if suite.full:
        commands += [
            ("replicate-jobs2", ["replicate", "--tables", "1", "--trials", "4", "--seed", "7",
                                 "--jobs", "2", "--out", "D", "--quiet"]),
            ("compare-jobs2", ["compare", "--scenario", suite.paper5, "--quick", "--methods",
                               "tabular,online,optimum", "--jobs", "2", "--out", "D", "--quiet"]),
        ]
    cases = []
    for name, args in commands:
        def sandbox_of(tag, name=name):
            return suite.sandbox("interrupts", name, tag)
        duration, uninterrupted = measure(category, args, sandbox_of)
        references = []
        for outcome, sandbox in uninterrupted:
            if category.check(outcome, (0,)):
                references.append(units_without_time(os.path.join(sandbox, "D", "units.jsonl")))
        if not references:
            continue
        reference = references[0]
        if any(r != reference for r in references[1:]) or not reference:
            category.record("bad results", f"uninterrupted runs of {suite.show(args)} differ "
                            "or wrote no units")
        category.notes.append(f"{name}: uninterrupted run {duration * 1000:.0f} ms, "
                              f"{len(reference)} units")
        for sig in signals:
            for i, delay in enumerate(kill_moments(duration)):
                def case(args=args, sig=sig, delay=delay, tag=f"{sig.name}-{i}",
                         sandbox_of=sandbox_of, reference=reference):
                    sandbox = sandbox_of(tag)
                    killed = kill_at(category, args, sandbox, delay, sig)
                    category.check(killed, (0,), signal_sent=sig, one_line_codes=(),
                                   expected=f"exit 0 or death by {sig.name} (130 after SIGTERM)")
                    rerun = category.command(args, cwd=sandbox,
                                             note=f"rerun after {sig.name} at {delay * 1000:.1f} ms")
                    category.check(rerun, (0,))
                    rows = units_without_time(os.path.join(sandbox, "D", "units.jsonl"))
                    differing = units_differing(reference, rows)
                    if differing:
                        category.record("units lost", category.describe(
                            rerun, "the units of the uninterrupted run",
                            f"UNITS LOST ({len(differing)}: {', '.join(differing[:3])}"
                            f"{', ...' if len(differing) > 3 else ''})"), amount=len(differing))
                cases.append(case)

    # A killed `run --trace T`: no T.tmp.* once the next run is done (at once after SIGTERM), and
    # T either absent or complete (equal to the uninterrupted run's).
    trace_args = ["run", "--scenario", suite.paper5, "--method", "tabular", "--epochs", "20000",
                  "--trace", "T"]
    def trace_sandbox(tag):
        return suite.sandbox("interrupts", "trace", tag)
    duration, uninterrupted = measure(category, trace_args, trace_sandbox)
    good = [sandbox for outcome, sandbox in uninterrupted if category.check(outcome, (0,))]
    if good:
        reference_trace = open(os.path.join(good[0], "T"), "rb").read()
        lines = reference_trace.count(b"\n")
        category.notes.append(f"run --trace: uninterrupted run {duration * 1000:.0f} ms, "
                              f"{lines} trace lines")

        def trace_problems(sandbox):
            problems = [f"left {name}" for name in sorted(os.listdir(sandbox))
                        if name.startswith("T.tmp")]
            path = os.path.join(sandbox, "T")
            if os.path.exists(path) and open(path, "rb").read() != reference_trace:
                problems.append(f"T is partial or differs ({os.path.getsize(path)} bytes, "
                                f"want {len(reference_trace)})")
            return problems

        for sig in signals:
            for i, delay in enumerate(kill_moments(duration)):
                def case(sig=sig, delay=delay, tag=f"{sig.name}-{i}"):
                    sandbox = trace_sandbox(tag)
                    killed = kill_at(category, trace_args, sandbox, delay, sig)
                    category.check(killed, (0,), signal_sent=sig, one_line_codes=(),
                                   expected=f"exit 0 or death by {sig.name} (130 after SIGTERM)")
                    problems = trace_problems(sandbox)
                    if sig == signal.SIGTERM and problems:
                        category.bad(killed, "after SIGTERM no T.tmp.* and T absent or complete",
                                     "LEFT BEHIND: " + "; ".join(problems))
                    if sig == signal.SIGKILL:
                        problems = [p for p in problems if not p.startswith("left")]
                        if problems:
                            category.bad(killed, "T absent or complete after SIGKILL",
                                         "PARTIAL RESULT: " + "; ".join(problems))
                        rerun = category.command(trace_args, cwd=sandbox,
                                                 note=f"rerun after SIGKILL at {delay * 1000:.1f} ms")
                        if category.check(rerun, (0,)):
                            problems = trace_problems(sandbox)
                            if not os.path.exists(os.path.join(sandbox, "T")):
                                problems.append("T is missing")
                            if problems:
                                category.bad(rerun, "after the next run: no T.tmp.* and T complete",
                                             "LEFT BEHIND: " + "; ".join(problems))
                cases.append(case)
    category.run_cases(cases, parallel=False)  # one at a time: the kill moments are times
    return category


# ---- 5. corruption ------------------------------------------------------------------------------

def manifest_case(change):
    """A corruption of manifest.json given as a function of its parsed dict."""
    def corrupt(manifest_text, units):
        manifest = json.loads(manifest_text)
        change(manifest)
        return json.dumps(manifest, indent=2), units
    return corrupt


def manifest_raw_case(change):
    def corrupt(manifest_text, units):
        return change(manifest_text), units
    return corrupt


def units_case(change):
    """A corruption of units.jsonl given as a function of its lines (the text of each, so that
    lines left alone stay byte for byte; a changed line may be returned as a dict)."""
    def corrupt(manifest_text, units):
        return manifest_text, change(list(units))
    return corrupt


def with_outcome(line, **fields):
    """A unit line (text) with fields added to or changed in its outcome, as a dict."""
    record = json.loads(line)
    record["outcome"] = dict(record["outcome"], **fields)
    return record


def flip_quick(m):
    m["settings"]["quick"] = not m["settings"]["quick"]


def conflicting(lines):
    """The unit of line 2 again as line 7, with another outcome."""
    return lines + [with_outcome(lines[1], wins=json.loads(lines[1])["outcome"].get("wins", 0) + 1)]


def corruption_cases(full):
    """(label, corrupt(manifest_text, unit lines) -> (manifest_text, unit lines or raw text),
    the files its message may name, regex of the field or problem it must name)."""
    deep = 150_000
    cases = [
        ("manifest.json: an unknown key", manifest_case(lambda m: m.update(bogus=1)),
         "manifest.json", "bogus"),
        ("manifest.json: an unknown key in settings",
         manifest_case(lambda m: m["settings"].update(bogus=1)), "manifest.json", "bogus"),
        ("manifest.json: a repeated key (same value)",
         manifest_raw_case(lambda t: t.replace("{", '{\n  "seed": "7",', 1)), "manifest.json", "seed"),
        ("manifest.json: a repeated key (another value)",
         manifest_raw_case(lambda t: t.replace("{", '{\n  "seed": "8",', 1)), "manifest.json", "seed"),
        ("manifest.json: a UTF-8 BOM first", manifest_raw_case(lambda t: "\ufeff" + t),
         "manifest.json", ""),
        ("manifest.json: settings.quick flipped", manifest_case(flip_quick),
         "manifest.json|units.jsonl", "quick|settings|unit"),
        ("manifest.json: another casevac_version",
         manifest_case(lambda m: m.update(casevac_version="0.0.1-other")), "manifest.json",
         "version"),
        ("manifest.json: another seed", manifest_case(lambda m: m.update(seed="8")),
         "manifest.json|units.jsonl", "seed"),
        (f"manifest.json: a value nested {deep} deep",
         manifest_raw_case(lambda t: t.replace('"git_revision": ', '"git_revision": ' + "[" * deep
                                               + "]" * deep + ", \"x\": ", 1)),
         "manifest.json", ""),
        ("manifest.json: just over 16 MiB",
         manifest_raw_case(lambda t: t[:-1].rstrip().rstrip("}") + " " * (INPUT_LIMIT_BYTES + 1 - len(t)) + "}\n"),
         "manifest.json", "16 MiB|limit|long|large"),
        ("units.jsonl: a unit line doubled", units_case(lambda r: r + [r[2]]),
         "units.jsonl", "line 7"),
        ("units.jsonl: two conflicting lines for one unit", units_case(conflicting),
         "units.jsonl", "line (2|7)"),
        ("units.jsonl: an unknown field inside an outcome",
         units_case(lambda r: r[:1] + [with_outcome(r[1], bogus=1)] + r[2:]),
         "units.jsonl", "line 2"),
        ("units.jsonl: blank lines only", lambda m, u: (m, "\n\n\n"), "units.jsonl", ""),
    ]
    if full:
        cases += [
            ("manifest.json: an unknown key in machine",
             manifest_case(lambda m: m["machine"].update(bogus=1)), "manifest.json", "bogus"),
            ("manifest.json: a repeated key in settings",
             manifest_raw_case(lambda t: t.replace('"settings": {', '"settings": {\n "trials": 2,', 1)),
             "manifest.json", "trials"),
            ("manifest.json: another profile list",
             manifest_case(lambda m: m.update(profiles=["paper"])), "manifest.json|units.jsonl",
             "profile|unit"),
            ("manifest.json: nested 150000 deep as an unknown key",
             manifest_raw_case(lambda t: t.replace("{", '{"bogus": ' + '{"a":' * deep + "1"
                                                   + "}" * deep + ",", 1)), "manifest.json", ""),
            ("units.jsonl: a unit line doubled next to itself",
             units_case(lambda r: r[:2] + [r[1]] + r[2:]), "units.jsonl", "line 3"),
            ("units.jsonl: an unknown field deeper in an outcome",
             units_case(lambda r: r[:1] + [with_outcome(r[1], greedy=dict(
                 json.loads(r[1])["outcome"]["greedy"], bogus=1))] + r[2:]),
             "units.jsonl", "line 2"),
            ("units.jsonl: a UTF-8 BOM first",
             lambda m, u: (m, "\ufeff" + "\n".join(u) + "\n"), "units.jsonl", "line 1"),
            (f"units.jsonl: a value nested {deep} deep",
             lambda m, u: (m, "\n".join(u[:3]) + "\n" + "[" * deep + "]" * deep + "\n"
                           + "\n".join(u[3:]) + "\n"), "units.jsonl", "line 4"),
        ]
    return cases


def check_corruption(suite):
    """Corruptions of a finished run directory: `report` warns naming the file (exit 0) or refuses
    it (exit 2, one line); `report --strict` refuses it; a resume warns or refuses, losing nothing."""
    category = Category("corruption", suite)
    base = os.path.join(suite.sandbox("corruption"), "base")
    replicate = ["replicate", "--tables", "1", "--trials", "2", "--seed", "7", "--quiet"]
    outcome = category.command(replicate + ["--out", base], note="the base run")
    if not category.check(outcome, (0,)):
        return category
    manifest_text = open(os.path.join(base, "manifest.json")).read()
    unit_lines = [line for line in open(os.path.join(base, "units.jsonl")).read().split("\n") if line]
    reference = units_without_time(os.path.join(base, "units.jsonl"))
    cases = []

    for index, (label, corrupt, files, problem) in enumerate(corruption_cases(suite.full)):
        new_manifest, new_units = corrupt(manifest_text, unit_lines)
        if isinstance(new_units, list):
            new_units = "\n".join(u if isinstance(u, str) else
                                  json.dumps(u, separators=(",", ":"), sort_keys=True)
                                  for u in new_units) + "\n"

        def copy(tag, new_manifest=new_manifest, new_units=new_units, index=index):
            directory = os.path.join(suite.work, "corruption", f"case-{index}-{tag}")
            shutil.copytree(base, directory)
            write(os.path.join(directory, "manifest.json"), new_manifest)
            write(os.path.join(directory, "units.jsonl"), new_units)
            return directory

        def names_it(outcome, files=files, problem=problem):
            """A stderr line names the file and the field or problem."""
            return any(re.search(files, line) and re.search(problem, line)
                       for line in outcome.stderr_lines())

        def names_file(outcome, files=files):
            """The error or a warning before it names the file."""
            if not any(re.search(files, line) for line in outcome.stderr_lines()):
                category.bad(outcome, f"exit 2 with a message naming /{files}/",
                             "THE MESSAGE DOES NOT NAME THE FILE")

        def report_case(label=label, copy=copy, files=files, problem=problem, names_it=names_it,
                        names_file=names_file):
            outcome = category.command(["report", copy("report")], note=label)
            if category.check(outcome, (0, 2),
                              expected="exit 2 naming the file, or exit 0 with a warning naming it"):
                if outcome.code == 2:
                    names_file(outcome)
                elif not names_it(outcome):
                    silent = not any(re.search(files, line) for line in outcome.stderr_lines())
                    category.bad(outcome, f"exit 2, or a warning naming /{files}/"
                                 + (f" and /{problem}/" if problem else ""),
                                 "SILENTLY ACCEPTED" if silent
                                 else "THE WARNING DOES NOT NAME THE PROBLEM")

        def strict_case(label=label, copy=copy, names_file=names_file):
            outcome = category.command(["report", "--strict", copy("strict")], note=label)
            if category.check(outcome, (2,)):
                names_file(outcome)

        def resume_case(label=label, copy=copy, files=files, names_it=names_it):
            directory = copy("resume")
            before = units_without_time(os.path.join(directory, "units.jsonl"), ignore=("bogus",))
            outcome = category.command(replicate + ["--out", directory], note="resume: " + label)
            if not category.check(outcome, (0, 2), expected="exit 0 after a warning, or exit 2"):
                return
            rows = units_without_time(os.path.join(directory, "units.jsonl"), ignore=("bogus",))
            if outcome.code == 0:
                if not any(re.search(files, line) or "warning" in line.lower()
                           for line in outcome.stderr_lines()):
                    category.bad(outcome, f"exit 2, or a warning (naming /{files}/)",
                                 "SILENTLY ACCEPTED")
                lost = units_missing(reference, rows)
            else:
                lost = units_missing([r for r in reference if r in set(before)], rows)
            if lost:
                category.record("units lost", category.describe(
                    outcome, "every unit of the run kept", f"UNITS LOST ({len(lost)}: "
                    f"{', '.join(lost[:3])}{', ...' if len(lost) > 3 else ''})"), amount=len(lost))

        cases += [report_case, strict_case, resume_case]
    category.run_cases(cases)
    return category


# =================================================================================================

CATEGORIES = {
    "scenarios": check_scenarios,
    "flags": check_flags,
    "outputs": check_outputs,
    "interrupts": check_interrupts,
    "corruption": check_corruption,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--casevac", required=True, help="the casevac binary")
    parser.add_argument("--assets", required=True, help="the assets directory (scenarios/ ...)")
    parser.add_argument("--full", action="store_true", help="the long probe")
    parser.add_argument("--category", action="append", choices=sorted(CATEGORIES),
                        help="run only this category (repeatable)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2,
                        help="commands run at once (default: the CPU count)")
    parser.add_argument("--keep", metavar="DIR", help="work in DIR (new or empty) and keep it")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help="seed of the inputs")
    parser.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT,
                        help="seconds a command may take (default %(default)s)")
    parser.add_argument("--memory-limit-mib", type=int, default=DEFAULT_MEMORY_LIMIT_MIB,
                        help="address space per command, 0 for none (default %(default)s)")
    parser.add_argument("--max-listed", type=int, default=0,
                        help="list at most this many failures per category (0: all)")
    args = parser.parse_args()
    if not os.access(args.casevac, os.X_OK):
        sys.exit(f"robustness.py: --casevac {args.casevac}: not an executable file")
    if not os.path.isfile(os.path.join(args.assets, "scenarios", "paper-5x5.json")):
        sys.exit(f"robustness.py: --assets {args.assets}: no scenarios/paper-5x5.json")
    if args.memory_limit_mib > 0:  # inherited by every command
        limit = args.memory_limit_mib * 1024 * 1024
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    suite = Suite(args)
    # SIGTERM or SIGHUP (a CI timeout, a closed terminal): end like Ctrl-C, so that the finally
    # below ends the commands still running, undoes chattr +i and removes the work directory.
    def interrupted(number, frame):
        raise KeyboardInterrupt(signal_name(number))
    signal.signal(signal.SIGTERM, interrupted)
    signal.signal(signal.SIGHUP, interrupted)
    names = args.category or list(CATEGORIES)
    print(f"casevac robustness ({suite.mode} mode, seed {suite.seed}, {suite.jobs} jobs): "
          f"{suite.show([suite.casevac])} = {suite.casevac}; $W = {suite.work}"
          + ("" if suite.keep else " (removed at the end; --keep DIR keeps it)"), flush=True)
    started = time.monotonic()
    failed = False
    try:
        for name in names:
            category_started = time.monotonic()
            category = CATEGORIES[name](suite)
            failed |= category.failed()
            print(f"{category.summary()}  ({time.monotonic() - category_started:.1f} s)")
            for note in category.notes:
                print(f"  note: {note}")
            for seconds, shown in category.slowest:
                print(f"  slowest: {seconds:.1f} s  {shown}")
            listed = sorted(category.failures, key=lambda f: f[0])
            if args.max_listed:
                listed = listed[:args.max_listed]
            for _, _, text in listed:
                print("  " + text.replace("\n", "\n  "))
            if len(listed) < len(category.failures):
                print(f"  ... and {len(category.failures) - len(listed)} more failures")
            sys.stdout.flush()
    finally:
        suite.cleanup()
    print(f"robustness: {'FAILED' if failed else 'passed'} in {time.monotonic() - started:.1f} s")
    return 1 if failed else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except KeyboardInterrupt as stop:
        print(f"robustness: interrupted ({stop or 'SIGINT'}); the work directory is removed",
              file=sys.stderr)
        sys.exit(130)
