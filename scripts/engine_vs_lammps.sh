#!/usr/bin/env bash
# The same-packing comparison of the engine with LAMMPS over realisations (the fidelity issue,
# item 1; docs/validation.md, "The engine against LAMMPS over realisations"). For each seed:
# the engine settles the cell and shears it (`build`, OUT/seed-S/ours); `lammps export --from`
# gives the same settled packing and settings to Debian's lmp (OUT/seed-S/theirs), which shears
# it; `lammps import` and `build` analyse its dumps as the engine's run is analysed. Then
# validation/engine_pair compares W(z) and the granular temperature height by height, as the
# mean relative difference over the seeds with its standard error (OUT/engine_pair.json).
#
#   scripts/engine_vs_lammps.sh PRESET OUT SEEDS [--set KEY=VALUE ...] [--resume]
#     SEEDS: a comma-separated list (4321,4322,4323)
#
# Resumable: run it again with the same arguments (and --resume when a simulation was cut
# short): finished seeds are kept, an unfinished engine run resumes from its checkpoint, and a
# LAMMPS run that did not finish is run again from its exported packing.
# The engine runs on all cores (`-j`), lmp on as many MPI ranks (LMP_RANKS, default: the
# number of cores); they never run at once.
set -euo pipefail
bin=${SFSREPORT:-build/app/sfsreport}
pair=${ENGINE_PAIR:-build/validation/engine_pair}
[ $# -ge 3 ] || { echo "usage: $0 PRESET OUT SEEDS [--set KEY=VALUE ...] [--resume]" >&2; exit 2; }
preset=$1 out=$2 seeds=$3
shift 3
sets=() resume=()
while [ $# -gt 0 ]; do
  case $1 in
    --set) [ $# -ge 2 ] || { echo "$0: --set needs KEY=VALUE" >&2; exit 2; }; sets+=(--set "$2"); shift 2 ;;
    --resume) resume=(--resume); shift ;;
    *) echo "$0: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
ranks=${LMP_RANKS:-$(nproc)}
mpi=(mpirun -np "$ranks")
# Open MPI refuses root unless told (a container's CI runs as root).
if [ "$(id -u)" = 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
command -v lmp > /dev/null || { echo "$0: lmp (Debian package lammps) is not installed" >&2; exit 1; }
[ -x "$pair" ] || { echo "$0: $pair is missing: build the project first (cmake --build build)" >&2; exit 1; }

folders=()
IFS=, read -r -a seed_list <<< "$seeds"
for seed in "${seed_list[@]}"; do
  [[ $seed =~ ^[0-9]+$ ]] || { echo "$0: seed '$seed' is not a non-negative integer" >&2; exit 2; }
  ours=$out/seed-$seed/ours theirs=$out/seed-$seed/theirs
  echo "seed $seed: the engine" >&2
  if [ -f "$ours/report.json" ]; then "$bin" build -p "$preset" "${sets[@]}" --set "seed=$seed" -o "$ours"
  else "$bin" build -p "$preset" "${sets[@]}" --set "seed=$seed" -o "$ours" "${resume[@]}"; fi
  if [ ! -f "$theirs/fields.h5" ]; then
    echo "seed $seed: LAMMPS from the same packing" >&2
    "$bin" lammps export -p "$preset" "${sets[@]}" --set "seed=$seed" --from "$ours" -o "$theirs"
    (cd "$theirs" && "${mpi[@]}" lmp -in deck.in -log log.lammps -screen none)
    "$bin" lammps import "$theirs"
  fi
  "$bin" build -p "$preset" "${sets[@]}" --set "seed=$seed" -o "$theirs"
  folders+=("$ours" "$theirs")
done
"$pair" --json "$out/engine_pair.json" "${folders[@]}"
