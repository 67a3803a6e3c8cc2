#!/bin/bash
# Paired A/B of two sfsreport builds on a preset's own drive: each round resumes the same
# settled packing (RUN/checkpoints/settled.ckpt, from a finished `sfsreport build`) with each
# binary in turn, for DRIVE t0 of driving with the sampler, on THREADS threads, and reads the
# drive's grain-steps/s from simulation.json. The order turns each round (A B, B A, ...), so
# that this machine's slow minutes fall on both alike; the ratio B/A is formed within each
# round and printed per round, with the geometric mean. Run it with the machine to itself.
# In an hour when the machine's speed swings from minute to minute, consecutive runs can
# mislead: for one thread, bench/ab_slice.py (the builds taking turns on one core) is good to
# about 1 % (bench/README.md).
#
#   bench/ab_drive.sh BIN_A BIN_B RUN [ROUNDS=4, even] [DRIVE=15] [THREADS=2]
set -euo pipefail
usage() { echo "usage: $0 BIN_A BIN_B RUN [ROUNDS (even)] [DRIVE t0] [THREADS]" >&2; exit 2; }
[ $# -ge 3 ] || usage
a=$1 b=$2 run=$3 rounds=${4:-4} drive=${5:-15} threads=${6:-2}
for bin in "$a" "$b"; do [ -x "$bin" ] || { echo "$0: not an executable: $bin" >&2; exit 2; }; done
[ -f "$run/checkpoints/settled.ckpt" ] && [ -f "$run/preset.json" ] ||
  { echo "$0: $run has no checkpoints/settled.ckpt and preset.json (a finished build)" >&2; exit 2; }
case $rounds in '' | *[!0-9]* | 0) usage ;; esac
[ $((rounds % 2)) = 0 ] || { echo "$0: ROUNDS must be even (the order turns each round)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# One drive of BIN: RUN's log, preset and settled packing copied into a fresh folder and
# resumed, so that the drive starts from the same packing every time.
rate() {
  local bin=$1 dir=$tmp/run
  rm -rf "$dir" && mkdir -p "$dir/checkpoints"
  cp "$run/checkpoints/settled.ckpt" "$dir/checkpoints/"
  cp "$run/run.log" "$run/preset.json" "$dir/"
  "$bin" --quiet -j "$threads" simulate -p "$run/preset.json" -o "$dir" --resume \
    --set run.duration="$drive" --set sampling.t_start=0 --set sampling.t_end="$drive" --set run.checkpoint_every=100000000
  /usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["summary"]["grain_steps_per_second"] / 1e6)' "$dir/simulation.json"
}
echo "A: $a"; echo "B: $b"; echo "drive: $run, $drive t0 from its settled packing, $threads thread(s), $rounds rounds"
printf '%-6s %12s %12s %8s\n' round "A [M/s]" "B [M/s]" "B/A"
log_sum=0
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) = 1 ]; then ra=$(rate "$a"); rb=$(rate "$b"); else rb=$(rate "$b"); ra=$(rate "$a"); fi
  ratio=$(/usr/bin/python3 -c "print(f'{$rb / $ra:.4f}')")
  log_sum=$(/usr/bin/python3 -c "import math; print($log_sum + math.log($rb / $ra))")
  printf '%-6s %12.2f %12.2f %8s\n' "$r" "$ra" "$rb" "$ratio"
done
/usr/bin/python3 -c "import math; print(f'geometric mean of B/A over $rounds rounds: {math.exp($log_sum / $rounds):.4f}')"
