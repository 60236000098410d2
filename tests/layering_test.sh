#!/usr/bin/env bash
# Usage: layering_test.sh SOURCE_DIR. The core's rooms depend one way (core/CMakeLists.txt):
# game on nothing, learn and plan on game only (never on each other), methods on those three,
# session on all four;
# core/ includes nothing of native/ or web/, GLPK only in plan/glpk_solver.cpp, and no
# <emscripten/...>, <iostream>, <fstream> or <chrono> (no printing, no I/O by path, no clock).
# The front ends reach the methods through the registry: native/ and web/ include the core's
# game/, methods/ and session/ rooms only (native/bench/, which times the hot paths below the
# adaptors, may include every room), and neither includes the other.
set -uo pipefail
source_dir=$1
cd "$source_dir/core/casevac" || exit 1
failures=0
allowed() {
  case $1 in
    game) echo "game" ;;
    learn) echo "game learn" ;;
    plan) echo "game plan" ;;
    methods) echo "game learn plan methods" ;;
    session) echo "game learn plan methods session" ;;
  esac
}
for room in game learn plan methods session; do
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
cd "$source_dir" || exit 1
while read -r line; do
  echo "FAIL: $line (front ends include casevac/game/, casevac/methods/ and casevac/session/ only)"
  failures=$((failures + 1))
done < <(grep -rn -E '#include "casevac/(learn|plan)/' native web --include='*.h' --include='*.cpp' |
         grep -v '^native/bench/')
while read -r line; do
  echo "FAIL: $line (native/ and web/ do not include each other)"
  failures=$((failures + 1))
done < <(grep -rn -E '#include "(\.\./)*web/' native --include='*.h' --include='*.cpp';
         grep -rn -E '#include "(\.\./)*native/|#include "(io|cli|replicate)/' web --include='*.h' --include='*.cpp')
[ "$failures" -eq 0 ] && echo "layering: every include points one way" || exit 1
