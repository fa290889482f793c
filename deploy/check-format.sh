#!/usr/bin/env bash
# Fails when a C++ source or header differs from what clang-format (the repository's
# .clang-format: Google based, 100 columns) makes of it. Usage: deploy/check-format.sh [--fix]
# Checks every tracked file under engine/ service/ tests/ (the generated protobuf code is not
# tracked). --fix rewrites the files in place instead.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v clang-format >/dev/null; then
  echo "check-format: clang-format is missing (deploy/install-deps.sh installs it)" >&2
  exit 1
fi
mapfile -t files < <(git ls-files 'engine/*.cpp' 'engine/*.hpp' 'engine/*.inc' 'engine/*.in' \
  'service/*.cpp' 'service/*.hpp' 'tests/*.cpp' 'tests/*.hpp' | grep -v '\.in$' || true)
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
bad=0
for f in "${files[@]}"; do
  if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "check-format: $f is not clang-format clean (deploy/check-format.sh --fix)" >&2
    bad=$((bad + 1))
  fi
done
if [ "$bad" -ne 0 ]; then
  echo "check-format: $bad of ${#files[@]} files need formatting" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files clean" >&2
