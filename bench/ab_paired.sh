#!/bin/bash
# Paired A/B of two bench_vs_lammps runs on one core each: each round runs both at the same
# time, one per core, and the next round swaps the cores, so that a core's speed (on a
# shared machine the two differ by tens of per cent for minutes at a time) cancels in each
# pair of rounds' geometric mean of B/A (bench/README.md).
#
#   bench/ab_paired.sh BUILD_A[:MODE[:STEPS]] BUILD_B[:MODE[:STEPS]] [ROUNDS=6, even] [STEPS=3000]
#   MODE: ours (this engine on one thread, the default) or lammps (LAMMPS on one process,
#   which the bench runs as a child on the same core): BUILD:lammps:3000 BUILD:ours:8000
#   gives this engine against LAMMPS, core for core. A side's own STEPS (default: the
#   last argument) lets the faster side run as long as the slower one, so that each
#   is timed while the other runs.
#   EA='VAR=value' / EB='VAR=value': environment for one side only.
# Set SFS_BENCH_STATE=file, or every round prepares the packing again (48 000 steps).
set -euo pipefail
usage() { echo "usage: $0 BUILD_A[:ours|lammps[:STEPS]] BUILD_B[:ours|lammps[:STEPS]] [ROUNDS (even)] [STEPS]" >&2; exit 2; }
[ $# -ge 2 ] || usage
rounds=${3:-6} steps=${4:-3000}
# BUILD, BUILD:MODE or BUILD:MODE:STEPS (a path may itself hold a colon: only a known mode
# and a number at the end are taken off).
side() {
  local spec=$1 n=""
  case $spec in *:ours:* | *:lammps:*) n=${spec##*:} spec=${spec%:*} ;; esac
  case $spec in
    *:ours | *:lammps) echo "${spec%:*}" "${spec##*:}" "${n:-$steps}" ;;
    *) echo "$spec" ours "${n:-$steps}" ;;
  esac
}
read -r a_bin a_mode a_steps < <(side "$1")
read -r b_bin b_mode b_steps < <(side "$2")
for b in "$a_bin" "$b_bin"; do
  [ -x "$b" ] || { echo "$0: not an executable: $b" >&2; exit 2; }
done
case $rounds in '' | *[!0-9]* | 0) echo "$0: ROUNDS must be a positive even integer, not '$rounds'" >&2; exit 2 ;; esac
[ $((rounds % 2)) = 0 ] || { echo "$0: ROUNDS must be even (the cores swap each round), not $rounds" >&2; exit 2; }
for n in "$steps" "$a_steps" "$b_steps"; do
  case $n in '' | *[!0-9]* | 0) echo "$0: STEPS must be a positive integer, not '$n'" >&2; exit 2 ;; esac
done
[ -n "${SFS_BENCH_STATE:-}" ] || echo "$0: SFS_BENCH_STATE is not set: each round prepares the packing" >&2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
rate() { grep -o '[0-9.]* M grain-steps/s' "$1" | head -1 | cut -d' ' -f1 || true; }
digest() { grep -o 'digest [0-9a-f]*' "$1" | head -1 | cut -d' ' -f2 || true; }
ratios=()
for r in $(seq "$rounds"); do
  if [ $((r % 2)) = 1 ]; then ca=0 cb=1; else ca=1 cb=0; fi
  # shellcheck disable=SC2086  # EA/EB are lists of assignments
  env ${EA:-} OMP_NUM_THREADS=1 taskset -c $ca "$a_bin" 10000 "$a_steps" "$a_mode" 1 >"$out/a" 2>&1 & pa=$!
  # shellcheck disable=SC2086
  env ${EB:-} OMP_NUM_THREADS=1 taskset -c $cb "$b_bin" 10000 "$b_steps" "$b_mode" 1 >"$out/b" 2>&1 & pb=$!
  sa=0 sb=0
  wait $pa || sa=$?
  wait $pb || sb=$?
  ra=$(rate "$out/a") rb=$(rate "$out/b")
  if [ $sa != 0 ] || [ $sb != 0 ] || [ -z "$ra" ] || [ -z "$rb" ]; then
    echo "$0: round $r failed (exit $sa / $sb):" >&2
    tail -3 "$out/a" "$out/b" >&2
    exit 1
  fi
  da=$(digest "$out/a") db=$(digest "$out/b")
  note=""
  [ "$a_mode" != ours ] || [ "$b_mode" != ours ] || [ "$da" = "$db" ] ||
    note="  DIGESTS DIFFER: the builds do not give the same bits"
  echo "round $r: A ($a_mode) on core $ca $ra M/s, B ($b_mode) on core $cb $rb M/s (digests ${da:--} / ${db:--})$note"
  ratios+=("$(python3 -c "print($rb / $ra)")")
done
python3 - "${ratios[@]}" <<'PY'
import math, sys
r = [float(x) for x in sys.argv[1:]]
pairs = [math.sqrt(r[i] * r[i + 1]) for i in range(0, len(r), 2)]
print("B/A per pair of rounds:", " ".join(f"{p:.3f}" for p in pairs))
print(f"B/A geometric mean: {math.exp(sum(map(math.log, pairs)) / len(pairs)):.3f}")
PY
