#!/usr/bin/env bash
# All six experiments of the paper in the simulated cell: the simulation under its four weight
# settings (Sec. III, Fig. 6a-d) and the autonomous and cooperative experiments (Sec. IV, Fig. 13).
# Writes out/<scenario>.jsonl for each and prints their timelines. Run from anywhere.
set -euo pipefail
cd "$(dirname "$0")/.."
COSTBT="${COSTBT:-.venv/bin/costbt}"
PYTHON="${PYTHON:-.venv/bin/python}"
mkdir -p out
traces=()
for setting in duration ergonomics distance mixed; do
    "$COSTBT" run trees/paper/simulation.xml --backend sim \
        --scenario "trees/paper/simulation-$setting.scenario.yaml" --trace "out/simulation-$setting.jsonl"
    traces+=("out/simulation-$setting.jsonl")
done
for experiment in autonomous cooperative; do
    "$COSTBT" run trees/paper/experiment.xml --backend sim \
        --scenario "trees/paper/$experiment.scenario.yaml" --trace "out/$experiment.jsonl"
    traces+=("out/$experiment.jsonl")
done
"$PYTHON" examples/summarize_trace.py "${traces[@]}"
