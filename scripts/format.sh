#!/usr/bin/env bash
# Formats bioquad's C and C++ sources (the files git tracks) with the tree's .clang-format, which is written
# for clang-format 14 (Debian 12's; other versions format differently).
#
#   scripts/format.sh          rewrite the files in place
#   scripts/format.sh --check  change nothing; exit 1 and name the files that are not formatted (ctest
#                              format_check). Exit 77 (ctest: skipped) when clang-format 14 is not installed:
#                              scripts/setup.sh --test installs it.
#
# Environment: CLANG_FORMAT (default: clang-format-14, else clang-format if it is version 14).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  *) echo "format.sh: unknown argument '$1' (usage: scripts/format.sh [--check])" >&2; exit 2 ;;
esac
cf=${CLANG_FORMAT:-$(command -v clang-format-14 || command -v clang-format || true)}
if [ -z "$cf" ] || ! "$cf" --version | grep -q 'version 14\.'; then
  echo "format.sh: clang-format 14 not found (scripts/setup.sh --test installs clang-format-14)" >&2
  exit 77
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.c' '*.h' '*.cpp' '*.hpp')
else  # a source tree without git (an unpacked archive): the same kinds of file, build trees left out
  mapfile -t files < <(find . -path ./build -prune -o -path ./.venv -prune -o \
    \( -name '*.c' -o -name '*.h' -o -name '*.cpp' -o -name '*.hpp' \) -type f -print | sed 's|^\./||' | sort)
fi
if [ "$check" -eq 0 ]; then
  "$cf" -i --style=file "${files[@]}"
  exit 0
fi
# One run over every file; clang-format names each unformatted one in its "file:line:col: error:" lines.
mapfile -t bad < <("$cf" --style=file --dry-run --Werror "${files[@]}" 2>&1 |
  sed -nE 's/^([^:]+):[0-9]+:[0-9]+: error: .*/\1/p' | sort -u)
if [ "${#bad[@]}" -gt 0 ]; then
  printf 'format.sh: %d of %d files are not formatted (scripts/format.sh formats them):\n' "${#bad[@]}" "${#files[@]}" >&2
  printf '  %s\n' "${bad[@]}" >&2
  exit 1
fi
echo "format.sh: ${#files[@]} files formatted with .clang-format"
