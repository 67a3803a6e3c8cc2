#!/usr/bin/env bash
# The same-packing comparison of the engine with LAMMPS (scripts/engine_vs_lammps.sh) on a small
# linear cell, in the fidelity issue's two regimes (docs/validation.md, "The engine against
# LAMMPS over realisations"):
#   slow  soft contacts (k_n = 2e4, dt = 3.125e-4), V = 0.05 d/t0 for 160 t0, averaged 40-160 t0;
#   fast  the paper's stiff contacts (k_n = 2e5, dt = 1e-4), V = 0.5 d/t0 for 40 t0, averaged 10-40 t0.
# Both: 16 d x 5 d periodic, 1250 grains (about 12 d deep), flat side walls sliding with their
# plates, a square floor lattice jittered 0.3 d in height, the overlap guard at 0.1 d as in
# `linear` (soft grains under ~12 d reach 5 % of d for a moment): the issue's cell, narrower and
# shallower, so that a pair of runs takes about two minutes on 2 cores and tens of seeds fit in
# an hour. The `slow` test label runs a few seeds of it (tests/test_engine_vs_lammps.cpp).
#
#   validation/engine_vs_lammps_small.sh slow|fast OUT SEEDS [--resume]
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 slow|fast OUT SEEDS [--resume]" >&2; exit 2; }
regime=$1 out=$2 seeds=$3
shift 3
here=$(cd "$(dirname "$0")/.." && pwd)
cell=(--set geometry.grains=1250 --set geometry.box_height=30 --set geometry.linear.width_x=16 --set geometry.linear.length_y=5
      --set geometry.side_walls=flat --set geometry.base_lattice=square --set geometry.wall_jitter=0.3 --set integration.max_overlap=0.1
      --set render.width=400 --set render.height=300)
case $regime in
  slow) regime_sets=(--set integration.dt=3.125e-4 --set driving.velocity=0.05 --set run.duration=160
                     --set sampling.t_start=40 --set sampling.t_end=160 --set sampling.every=800) ;;
  fast) regime_sets=(--set material.kn=2e5 --set material.kt_over_kn=0.2857142857142857 --set material.gamma_n=50
                     --set material.gamma_t=0 --set integration.dt=1e-4 --set driving.velocity=0.5 --set run.duration=40
                     --set sampling.t_start=10 --set sampling.t_end=40 --set sampling.every=2500) ;;
  *) echo "$0: the regime is slow or fast, not '$regime'" >&2; exit 2 ;;
esac
exec "$here/scripts/engine_vs_lammps.sh" ci "$out" "$seeds" "${cell[@]}" "${regime_sets[@]}" "$@"
