#!/usr/bin/env bash
# The sector issue's statistical equivalence of a sector and its full cell (docs/validation.md,
# "Sector against full cell"): a small cylinder whose zone is clear of the axis and the inner
# wall (R_s = 12 d, H/R_s about 0.4, an inner wall at 3 d in both), run as the full cell and as a
# 90-degree sector with the same grains per area, then compared by `report --compare`: W(z),
# the zone's centre r_c(z) and the fits of every stress ratio, each difference against the two
# runs' combined statistical errors. Resumable: run it again with --resume to continue.
#   scripts/sector_equivalence.sh [OUT=runs/sector-equivalence] [--resume]
set -euo pipefail
bin=${SFSREPORT:-build/app/sfsreport}
out=${1:-runs/sector-equivalence}
shift $(( $# > 0 ? 1 : 0 ))
cell=(--set geometry.box_height=20
      --set geometry.cylindrical.inner_radius=3
      --set driving.omega=0.05
      --set run.duration=380 --set run.checkpoint_every=100000
      --set sampling.t_start=126 --set sampling.t_end=380 --set sampling.blocks=20
      --set analysis.I_cut=1.5e-3 --set "analysis.I_cut_scan=[3.75e-4,7.5e-4,1.5e-3,3e-3,6e-3]")
"$bin" build -p cylindrical-small "${cell[@]}" --set geometry.grains=3770 -o "$out/full" "$@"
"$bin" build -p cylindrical-small "${cell[@]}" --set geometry.grains=943 --set geometry.cylindrical.sector=90 \
  -o "$out/sector-90" "$@"
"$bin" report --compare "$out/full" "$out/sector-90" -o "$out/compare"
/usr/bin/python3 - "$out/compare/compare.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
rows = [r for r in c["differences"] if r["verdict"] != "not comparable"]
bad = [r for r in rows if r["verdict"] != "consistent"]
print(f"{len(rows) - len(bad)} of {len(rows)} compared quantities consistent within their combined statistical errors")
for r in rows:
    print(f'  {r["quantity"]:<40} full {r["a"]:.4g} ± {r["a_err"] or 0:.2g}   sector {r["b"]:.4g} ± {r["b_err"] or 0:.2g}   '
          f'{r["deviation_sigmas"]:.2f} errors  {r["verdict"]}')
PY
