# shellcheck shell=bash
# Sourced by lib.sh (the CLI test scripts) and by tests/slurm/slurm_test.sh; defines functions
# only, no variables or traps.

# The units of a units.jsonl without their timings (every field named *seconds*, at any depth),
# sorted: what must not depend on --jobs, shards or the machine.
units_without_time() {
  python3 -c '
import json, sys
def untimed(value):
    if isinstance(value, dict):
        return {k: untimed(v) for k, v in value.items() if "seconds" not in k}
    return [untimed(v) for v in value] if isinstance(value, list) else value
rows = [untimed(json.loads(l)) for l in open(sys.argv[1]) if l.strip()]
print("\n".join(sorted(json.dumps(r, sort_keys=True) for r in rows)))' "$1"
}
