#!/usr/bin/env bash
# The paper's cooperative experiment (Fusaro et al. 2021, Fig. 12-13b) in the simulated cell:
# writes out/cooperative.jsonl and prints the timeline (weights, plans, task claims and completions).
# Run from the repository root: examples/cooperative.sh   (COSTBT=path/to/costbt to use another one)
set -euo pipefail
cd "$(dirname "$0")/.."
COSTBT="${COSTBT:-.venv/bin/costbt}"
PYTHON="${PYTHON:-.venv/bin/python}"
mkdir -p out
"$COSTBT" run trees/paper/experiment.xml --backend sim --scenario trees/paper/cooperative.scenario.yaml \
    --trace out/cooperative.jsonl
"$PYTHON" examples/summarize_trace.py out/cooperative.jsonl
