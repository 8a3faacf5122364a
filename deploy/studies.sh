#!/usr/bin/env bash
# The paper's studies on the V2V-Sim test split with the shipped weights, as reported in
# the README and docs/studies/ (each writes STUDY.json, STUDY.md and STUDY.png there).
# Table 1 scores 500 frames; the parameter sweeps 100 frames per level. ~40 min on 2 cores.
# Usage: bash deploy/studies.sh [study ...]   (default: all)
set -euo pipefail
cd "$(dirname "$0")/.."
V2V=./build/v2v
studies=("$@")
[ ${#studies[@]} -eq 0 ] && studies=(table1 delay pose-noise density compression mixed visibility)
for s in "${studies[@]}"; do
  case "$s" in
    table1) "$V2V" eval --study table1 --split test --snippets 50 --frame-stride 25 --study-dir docs/studies ;;
    *) "$V2V" eval --study "$s" --split test --snippets 20 --frame-stride 50 --study-dir docs/studies ;;
  esac
done
