#!/usr/bin/env bash
# Draws the paper's two trees for the README with the costbt CLI (textbook style):
# NAME.dot and NAME.mmd (text, compared by tests/render/test_readme_diagrams.py), NAME.svg and NAME.png.
#
#   docs/diagrams/regen.sh [OUT_DIR]      # default: docs/diagrams itself (what `make diagrams` runs)
#
# COSTBT names the command to run (default: .venv/bin/costbt); FORMATS the outputs (default: dot mmd svg png;
# svg and png need graphviz's `dot`).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
out="${1:-$here}"
read -r -a costbt <<<"${COSTBT:-$repo/.venv/bin/costbt}"
read -r -a formats <<<"${FORMATS:-dot mmd svg png}"
mkdir -p "$out"
for tree in experiment simulation; do
    for ext in "${formats[@]}"; do
        "${costbt[@]}" diagram "$repo/trees/paper/$tree.xml" --style textbook -o "$out/$tree.$ext" >/dev/null
    done
done
