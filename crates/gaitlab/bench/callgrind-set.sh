#!/usr/bin/env bash
# Instructions per simulated 16 s of every case of `gaitlab bench --set` (the SET table in
# crates/gaitlab/src/commands/bench.rs; docs/simulator.md, "Speed"): `gaitlab simulate` with
# the case's options under callgrind, the whole process. Prints "case<TAB>instructions<TAB>steps".
# Usage: crates/gaitlab/bench/callgrind-set.sh [path/to/gaitlab]   (default target/release/gaitlab)
set -euo pipefail
bin=${1:-target/release/gaitlab}
root=$(cd "$(dirname "$0")/../../.." && pwd)
friction=$(mktemp --suffix=.toml)
trap 'rm -f "$friction"' EXIT
printf '[robot.contact]\nfriction = 0.6\n' >"$friction"
ground="--terrain $root/configs/terrain/exp2-profile.csv"
mu="--config $friction"
while IFS='|' read -r name args; do
  out=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" simulate $args 2>&1)
  refs=$(grep -o 'refs: *[0-9,]*' <<<"$out" | tr -dc '0-9')
  steps=$(grep -o '16.0 s, [0-9]* steps' <<<"$out" | grep -o '[0-9]* steps' | tr -dc '0-9')
  printf '%s\t%s\t%s\n' "$name" "$refs" "$steps"
done <<CASES
thesis walk|--phi-l 0.4 --phi-t -0.4
long stroke|--phi-l 1.0 --phi-t -1.0
fast|--phi-l 1.2 --phi-t -0.3
faster|--phi-l 1.4 --phi-t -0.1
cliff edge|--phi-l 1.5 --phi-t 0.2
over the cliff|--phi-l 1.65 --phi-t 0.35
fast stroke|--phi-l 1.8 --phi-t 0.6
stalled start|--phi-l 1.5 --phi-t -0.35
tetrapod|--gait tetrapod
ripple|--gait ripple
wave|--gait wave
Exp. 2 ground|$ground
Exp. 2 ground, fast|$ground --phi-l 1.2 --phi-t -0.3
random start|--seed 7
thesis walk, mu 0.6|$mu
faster, mu 0.6|$mu --phi-l 1.4 --phi-t -0.1
cliff edge, mu 0.6|$mu --phi-l 1.5 --phi-t 0.2
fast stroke, mu 0.6|$mu --phi-l 1.8 --phi-t 0.6
CASES
