#!/usr/bin/env bash
# The attack suite on real V2VNet + codec fleets (issue 25). A rogue participant built from the
# IDL alone (tests/dds_stack/idl_attacker_cyclone.cpp) runs one attack class at a time against
# a 3-SDV fleet — flood, prestart, replay, spoof, oversize, malformed — and every class at once
# against a secure fleet. Each run records its vehicles (MCAP) and is scored against the first
# clean run of the same scenario, paired frame by frame (`v2v score --mcap --against`: the AP
# differences with 95 % bootstrap intervals); a second clean run shows what timing alone moves.
# (The CI version, synthetic frames: tests/dds_stack/attack_suite_test.cc.)
#   usage: deploy/attack_suite.sh [OUT]      (default out/attack_suite; needs deploy/build.sh first)
# Writes OUT/attack_suite.json and OUT/attack_suite.md (a table); about 10 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
v2v="$root/build/v2v"
attacker="$root/build/tests/dds_stack/idl_attacker_cyclone"
out="$(mkdir -p "${1:-out/attack_suite}" && cd "${1:-out/attack_suite}" && pwd)"
for b in "$v2v" "$attacker"; do
  [ -x "$b" ] || { echo "attack_suite.sh: $b missing: run deploy/build.sh first" >&2; exit 1; }
done
command -v jq > /dev/null || { echo "attack_suite.sh: needs jq (deploy/install.sh)" >&2; exit 1; }

sdvs=3 frames=40 seed=300000 time_scale=0.3 rate=200
# The fleet's whole life on the wall clock: startup (5 + 1.5 per SDV) and its sweeps.
seconds=$(awk -v s="$sdvs" -v f="$frames" -v t="$time_scale" 'BEGIN { printf "%.0f", 5 + 1.5 * s + f * 0.1 / t + 2 }')

# run NAME CLASS SECURE [REFERENCE]: one fleet, attacked by CLASS (none: not at all), scored
# against the run REFERENCE (default clean).
run() {
  local name=$1 class=$2 secure=$3 reference=${4:-clean} dir="$out/$1" suffix="_atk_$1_$$"
  rm -rf "$dir" && mkdir -p "$dir"
  local args=(fleet --method v2vnet+codec --sdvs "$sdvs" --frames "$frames" --seed "$seed" --time-scale "$time_scale"
              --out "$dir" --record "$dir/rec" --topic-suffix "$suffix")
  [ "$secure" = 1 ] && args+=(--secure "$out/pki")
  echo "attack_suite: $name (attack: $class$([ "$secure" = 1 ] && echo ', secure'))"
  "$v2v" "${args[@]}" > "$dir/fleet.txt" 2>&1 &
  local fleet_pid=$!
  if [ "$class" != none ]; then
    local ids=""
    for _ in $(seq 200); do
      ids=$(cd "$dir" && ls node_*.log 2> /dev/null | sed 's/node_\(.*\)\.log/\1/' | paste -sd, -) || true
      [ "$(echo "$ids" | tr ',' '\n' | grep -c .)" -ge "$sdvs" ] && break
      sleep 0.05
    done
    CYCLONEDDS_URI="file://$root/deploy/dds/cyclonedds.xml" "$attacker" "$class" "$seconds" "v2v_features$suffix" "$ids" "$rate" \
      > "$dir/attacker.txt" 2>&1 || true
  fi
  wait "$fleet_pid" || { echo "attack_suite: the fleet of $name failed:" >&2; tail -20 "$dir/fleet.txt" >&2; exit 1; }
  if [ "$name" != clean ]; then
    "$v2v" score --mcap "$dir"/rec/*.mcap --against "$out/$reference"/rec/*.mcap --json "$dir/paired.json" > "$dir/score.txt"
  fi
}

run clean none 0
run clean_again none 0
for c in flood prestart replay spoof oversize malformed; do run "$c" "$c" 0; done
run secure_clean none 1
run secure_all all 1 secure_clean

# One row per run: what the attacker sent, what the nodes refused, fused frames per sweep, the
# receive path's CPU (ms per wall second per node), AP against its reference run (paired: clean;
# secure_all: secure_clean).
wall=$(awk -v f="$frames" -v t="$time_scale" 'BEGIN { print f * 0.1 / t }')
for name in clean clean_again flood prestart replay spoof oversize malformed secure_clean secure_all; do
  dir="$out/$name"
  sent=$(grep -o 'attacker: sent [0-9]*' "$dir/attacker.txt" 2> /dev/null | awk '{print $3}' || true)
  jq -c --arg name "$name" --arg sent "${sent:-0}" --argjson wall "$wall" \
     --slurpfile paired <( [ -f "$dir/paired.json" ] && cat "$dir/paired.json" || echo '{}') '
    { run: $name, forged_sent: ($sent | tonumber),
      rejected: .totals.accounting.rejected, rejected_by_reason: .totals.rejected,
      fused_per_sweep: .totals.fused_per_sweep, deadline_miss_rate: .totals.deadline_miss_rate,
      receive_cpu_ms_per_s: (([.nodes[].summary.cpu_ms.receive] | add) / (.nodes | length) / $wall),
      ap70: .accuracy.ap70, ap50: .accuracy.ap50,
      paired: ($paired[0].paired // null) }' "$dir/report.json"
done | jq -s '{sdvs: '"$sdvs"', frames: '"$frames"', seed: '"$seed"', time_scale: '"$time_scale"', attack_rate_hz: '"$rate"', runs: .}' \
  > "$out/attack_suite.json"

jq -r '
  def f(x; n): if x == null then "–" else (x * pow(10; n) | round / pow(10; n) | tostring) end;
  def d(p; m): if p == null then "(reference)" else
    (p.differences[m] as $x | "\(f($x.observed; 2)) [\(f($x.ci95[0]; 2)), \(f($x.ci95[1]; 2))]" + (if $x.separated then "" else " tie" end)) end;
  "| run | forged sent | rejected | fused/sweep | receive CPU ms/s/node | AP@0.7 | ΔAP@0.7 vs reference [95 %] | ΔAP@0.5 vs reference [95 %] |",
  "|---|---|---|---|---|---|---|---|",
  (.runs[] | "| \(.run) | \(.forged_sent) | \(.rejected) | \(f(.fused_per_sweep; 3)) | \(f(.receive_cpu_ms_per_s; 1)) | \(f(.ap70; 1)) | \(d(.paired; "ap70")) | \(d(.paired; "ap50")) |")
' "$out/attack_suite.json" > "$out/attack_suite.md"
cat "$out/attack_suite.md"
echo "attack_suite: $out/attack_suite.json"
