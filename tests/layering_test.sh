#!/usr/bin/env bash
# Usage: layering_test.sh SOURCE_DIR. The core's rooms depend one way (core/CMakeLists.txt):
# game on nothing, learn and plan on game only (never on each other), session on all three;
# core/ includes nothing of native/ or web/, GLPK only in plan/glpk_solver.cpp, and no
# <emscripten/...>, <iostream>, <fstream> or <chrono> (no printing, no I/O by path, no clock).
set -uo pipefail
cd "$1/core/casevac" || exit 1
failures=0
allowed() {
  case $1 in
    game) echo "game" ;;
    learn) echo "game learn" ;;
    plan) echo "game plan" ;;
    session) echo "game learn plan session" ;;
  esac
}
for room in game learn plan session; do
  while IFS=: read -r file _ include; do
    target=$(sed -E 's|.*"casevac/([a-z_]+)/.*|\1|' <<<"$include")
    if ! grep -qw "$target" <<<"$(allowed "$room")"; then
      echo "FAIL: $room/$file includes $include ($room may include: $(allowed "$room"))"
      failures=$((failures + 1))
    fi
  done < <(cd "$room" && grep -Hn '#include "casevac/' -- *.h *.cpp 2>/dev/null)
done
while read -r line; do
  echo "FAIL: $line"
  failures=$((failures + 1))
done < <(grep -rn -E '#include <(emscripten/|iostream|fstream|chrono)|#include "(native|web)/' . ;
         grep -rln '#include <glpk.h>' . | grep -v '^./plan/glpk_solver.cpp$' | sed 's/$/: includes <glpk.h>/')
[ "$failures" -eq 0 ] && echo "layering: every include points one way" || exit 1
