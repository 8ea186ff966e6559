#!/usr/bin/env bash
# Checks that the three builds CI makes (the headless tests, the Python module, the editor's
# tests) see the same features on every dependency of the engine and node library, so those
# compile once (hack/Cargo.toml). Exit 1 and a list of the packages that differ otherwise:
# add the missing features to hack/Cargo.toml.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
tree() { cargo tree --locked --prefix none -f '{p}|{f}' "$@" | sed 's/ (\*)//; s/ (proc-macro)//' | sort -u; }
tree -e normal,build,dev -p heliform-graph -p heliform-nodes -p heliform >"$tmp/headless"
tree -e normal,build -p heliform-python >"$tmp/python"
tree -e normal,build,dev -p heliform-editor >"$tmp/editor"
cargo tree --locked --prefix none -f '{p}' -e normal,build -p heliform-graph -p heliform-nodes |
  sed 's/ (\*)//; s/ (proc-macro)//' | sort -u >"$tmp/engine"
# For each dependency of the engine, its feature lines in each build; report those that differ.
differ=0
while read -r package; do
  [ -n "$package" ] || continue
  a="$(grep -F "$package|" "$tmp/headless" || true)"
  for build in python editor; do
    b="$(grep -F "$package|" "$tmp/$build" || true)"
    if [ "$a" != "$b" ]; then
      echo "features differ for $package: headless [${a#*|}] $build [${b#*|}]"
      differ=1
    fi
  done
done <"$tmp/engine"
exit "$differ"
