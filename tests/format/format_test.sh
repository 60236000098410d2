#!/usr/bin/env bash
# Every C++ file of the project is formatted as .clang-format says (clang-format-14, which
# scripts/setup.sh installs): the check CI runs. To format a file: clang-format-14 -i FILE.
# Usage: format_test.sh REPOSITORY_ROOT
set -euo pipefail
cd "$1"
format=$(command -v clang-format-14 || true)
[ -n "$format" ] || { echo "format_test: clang-format-14 is not installed (scripts/setup.sh)" >&2; exit 1; }
mapfile -t files < <(find core native web tests python examples -name build -prune -o \
                       \( -name '*.cpp' -o -name '*.h' \) -print 2>/dev/null | sort)
[ ${#files[@]} -gt 100 ] || { echo "format_test: found only ${#files[@]} C++ files" >&2; exit 1; }
unformatted=()
for file in "${files[@]}"; do
  "$format" --dry-run -Werror "$file" >/dev/null 2>&1 || unformatted+=("$file")
done
if [ ${#unformatted[@]} -gt 0 ]; then
  echo "format_test: ${#unformatted[@]} of ${#files[@]} C++ files differ from .clang-format" \
       "(clang-format-14 -i FILE):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  exit 1
fi
echo "format_test: ${#files[@]} C++ files formatted"
