#!/usr/bin/env bash
# Formats the project's C and C++ sources with the committed .clang-format (Debian clang-format).
#   tools/format.sh          rewrite the files in place
#   tools/format.sh --check  change nothing; list the files that differ and exit 1 (the test
#                            command runs this)
# Exit status: 0 formatted / clean, 1 files differ (--check), 2 clang-format missing or bad flag.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=fix
case "${1:-}" in
  "") ;;
  --check) mode=check ;;
  *) echo "usage: tools/format.sh [--check]" >&2; exit 2 ;;
esac
command -v clang-format >/dev/null || { echo "format: clang-format not found (tools/install-deps.sh installs it)" >&2; exit 2; }
mapfile -t files < <(git ls-files -- mcu shared bridge host_sim tests tools | grep -E '\.(c|cc|cpp|h|hpp)$')
if [ "$mode" = fix ]; then
  clang-format -i "${files[@]}"
  echo "format: ${#files[@]} files formatted"
  exit 0
fi
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  printf 'format: %d of %d files differ from .clang-format (run tools/format.sh):\n' "${#bad[@]}" "${#files[@]}"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "format: ${#files[@]} files clean"
