#!/bin/bash
# Paired A/B of two bench_vs_lammps builds on this engine alone, one thread: each round runs
# both at the same time, one per core, and the next round swaps the cores, so that a core's
# speed (on a shared machine the two differ by tens of per cent for minutes at a time)
# cancels in each pair of rounds' geometric mean of B/A (bench/README.md).
#
#   bench/ab_paired.sh BUILD_A BUILD_B [ROUNDS=6] [STEPS=3000]
#   EA='VAR=value' / EB='VAR=value': environment for one side only.
# Set SFS_BENCH_STATE=file to prepare the packing once and load it afterwards.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 BUILD_A BUILD_B [ROUNDS] [STEPS]" >&2
  exit 2
fi
a_bin=$1 b_bin=$2 rounds=${3:-6} steps=${4:-3000}
for b in "$a_bin" "$b_bin"; do
  [ -x "$b" ] || { echo "$0: not an executable: $b" >&2; exit 2; }
done
case $rounds in '' | *[!0-9]* | 0) echo "$0: ROUNDS must be a positive integer, not '$rounds'" >&2; exit 2 ;; esac
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
rate() { grep -o '[0-9.]* M grain-steps/s' "$1" | head -1 | cut -d' ' -f1; }
ratios=()
for r in $(seq "$rounds"); do
  if [ $((r % 2)) = 1 ]; then ca=0 cb=1; else ca=1 cb=0; fi
  # shellcheck disable=SC2086  # EA/EB are lists of assignments
  env ${EA:-} OMP_NUM_THREADS=1 taskset -c $ca "$a_bin" 10000 "$steps" ours 1 >"$out/a" 2>&1 &
  # shellcheck disable=SC2086
  env ${EB:-} OMP_NUM_THREADS=1 taskset -c $cb "$b_bin" 10000 "$steps" ours 1 >"$out/b" 2>&1 &
  wait
  ra=$(rate "$out/a") rb=$(rate "$out/b")
  [ -n "$ra" ] && [ -n "$rb" ] || { echo "$0: a run gave no rate:"; tail -3 "$out/a" "$out/b"; exit 1; } >&2
  echo "round $r: A on core $ca $ra M/s, B on core $cb $rb M/s ($(grep -o 'digest [0-9a-f]*' "$out/a" | head -1) / $(grep -o 'digest [0-9a-f]*' "$out/b" | head -1))"
  ratios+=("$(python3 -c "print($rb / $ra)")")
done
python3 - "${ratios[@]}" <<'PY'
import math, sys
r = [float(x) for x in sys.argv[1:]]
pairs = [math.sqrt(r[i] * r[i + 1]) for i in range(0, len(r) - 1, 2)]
print("B/A per pair of rounds:", " ".join(f"{p:.3f}" for p in pairs) or "(needs two rounds)")
print(f"B/A geometric mean over all rounds: {math.exp(sum(map(math.log, r)) / len(r)):.3f}")
PY
