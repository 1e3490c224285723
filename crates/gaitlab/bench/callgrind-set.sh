#!/usr/bin/env bash
# Instructions per simulated 16 s of every case of `gaitlab bench --set` (the cases that
# `gaitlab bench --cases` lists; docs/simulator.md, "Speed"): `gaitlab simulate` with the
# case's options under callgrind, the whole process. Prints "case<TAB>instructions<TAB>steps".
# Usage: crates/gaitlab/bench/callgrind-set.sh [path/to/gaitlab [cases.tsv]]
#   (default target/release/gaitlab, and the cases it lists; a cases file lets an older
#   build run today's set)
set -euo pipefail
bin=${1:-target/release/gaitlab}
root=$(cd "$(dirname "$0")/../../.." && pwd)
friction=$(mktemp --suffix=.toml)
trap 'rm -f "$friction"' EXIT
while IFS=$'\t' read -r name gait phi_l phi_t ground seed mu flight double_stance robot; do
  args=(simulate --gait "$gait" --phi-l "$phi_l" "--phi-t=$phi_t")
  [[ ${flight:--} != - ]] && args+=(--flight-time "$flight" --double-stance "$double_stance")
  [[ $ground == exp2 ]] && args+=(--terrain "$root/configs/terrain/exp2-profile.csv")
  [[ $seed != - ]] && args+=(--seed "$seed")
  if [[ $mu != - ]]; then
    printf '[robot.contact]\nfriction = %s\n' "$mu" >"$friction"
    args+=(--config "$friction")
  elif [[ ${robot:--} != - ]]; then
    # the [robot] tables of the experiment configuration the case names (numbers only)
    python3 -c 'import sys, tomllib
for k, v in tomllib.load(open(sys.argv[1], "rb")).get("robot", {}).items():
    print(f"[robot.{k}]"); [print(f"{n} = {x!r}") for n, x in v.items()]' \
      "$root/configs/$robot" >"$friction"
    args+=(--config "$friction")
  fi
  out=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "${args[@]}" 2>&1)
  refs=$(grep -o 'refs: *[0-9,]*' <<<"$out" | tr -dc '0-9')
  steps=$(grep -o '16.0 s, [0-9]* steps' <<<"$out" | grep -o '[0-9]* steps' | tr -dc '0-9')
  printf '%s\t%s\t%s\n' "$name" "$refs" "$steps"
done < <(if [[ $# -ge 2 ]]; then cat "$2"; else "$bin" bench --cases; fi)
