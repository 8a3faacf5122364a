#!/usr/bin/env bash
# README command one: install what is missing, build, and run the main job.
# For now the main job is V2V-Sim on the default scenario: a BEV picture of one frame
# (ego only vs all SDVs) and the dataset statistics, written to ./out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install.sh
bash deploy/build.sh
mkdir -p out
./build/v2v sim render --out out/bev.png
./build/v2v sim stats --split val --snippets 5 --samples 3 --json out/sim_stats.json
./build/v2v fleet --sdvs 5 --frames 50 --out out/fleet
echo "main job done: out/bev.png, out/sim_stats.json, out/fleet/report.json"
