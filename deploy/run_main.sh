#!/usr/bin/env bash
# README command one: install what is missing, build, and run the main job — a live fleet
# of 5 V2VNet vehicles (one process each; real perception, learned codec, DDS, link model,
# V2VNet aggregation) for 20 s of the default scenario, scored online, plus a BEV picture of
# a V2V-Sim frame and the dataset statistics. Everything is written to ./out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash deploy/install.sh
bash deploy/build.sh
mkdir -p out
./build/v2v sim render --out out/bev.png
./build/v2v sim stats --split val --snippets 5 --samples 3 --json out/sim_stats.json
# Slow motion (0.3x): five full pipelines on 2 cores hold it with < 1 % of events late, on this
# host's fast and slow spells alike (docs/bench/vehicle.md); at 1.0x five need more than two cores.
./build/v2v fleet --method v2vnet+codec --sdvs 5 --frames 200 --time-scale 0.3 --out out/fleet
echo "main job done: out/fleet/report.json, out/fleet/bev.png, out/bev.png, out/sim_stats.json"
