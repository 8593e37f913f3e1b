#!/usr/bin/env bash
# Checks that every tracked C++ file (*.h, *.cc, *.cpp) follows .clang-format.
# Prints the files that do not and exits 1 if there are any; changes nothing.
# Fix with: git ls-files '*.h' '*.cc' '*.cpp' | xargs clang-format-14 -i
# The version is pinned (clang-format-14, Debian 12's clang-format package)
# because other versions format some constructs differently.
set -euo pipefail
cd "$(dirname "$0")/.."

CLANG_FORMAT=${CLANG_FORMAT:-}
if [ -z "$CLANG_FORMAT" ]; then
  for c in clang-format-14 clang-format; do
    if command -v "$c" > /dev/null; then
      CLANG_FORMAT=$c
      break
    fi
  done
fi
if [ -z "$CLANG_FORMAT" ]; then
  echo "check_format: clang-format-14 not found (Debian package clang-format; scripts/setup.sh installs it)" >&2
  exit 2
fi
version=$("$CLANG_FORMAT" --version)
case "$version" in
  *"version 14."*) ;;
  *) echo "check_format: warning: $CLANG_FORMAT is not version 14 ($version); results may differ from CI" >&2 ;;
esac

mapfile -t files < <(git ls-files -- '*.h' '*.cc' '*.cpp')
present=()
for f in "${files[@]}"; do
  [ -f "$f" ] && present+=("$f")  # skip files deleted in the work tree but still in the index
done
# One clang-format process for all files (one per file costs a minute more on a
# loaded machine); each violation is reported as "FILE:LINE:COL: error: ...".
report=$("$CLANG_FORMAT" --dry-run --Werror "${present[@]}" 2>&1 > /dev/null) && status=0 || status=$?
mapfile -t bad < <(printf '%s\n' "$report" | sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u)
if [ "$status" -ne 0 ] && [ ${#bad[@]} -eq 0 ]; then
  echo "check_format: $CLANG_FORMAT failed:" >&2
  printf '%s\n' "$report" >&2
  exit 2
fi
if [ ${#bad[@]} -gt 0 ]; then
  echo "check_format: ${#bad[@]} of ${#files[@]} files do not follow .clang-format:" >&2
  printf '  %s\n' "${bad[@]}" >&2
  echo "fix with: git ls-files '*.h' '*.cc' '*.cpp' | xargs $CLANG_FORMAT -i" >&2
  exit 1
fi
echo "check_format: all ${#files[@]} files follow .clang-format"
