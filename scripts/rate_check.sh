#!/usr/bin/env bash
# The paper's rate check of Fig. 4 (docs/validation.md, "The cylinder's rate check"): the
# `cylindrical` cell driven three times slower, Omega = 0.005 rad/t0, over the same number of
# turns, then W(z) against the preset's own run height by height. The slow run is a one-member
# sweep with --same-strain, so that the run and sampling times scale as 1/Omega and I_cut as
# Omega by the tool's own rule (app/sweep.cpp, at_equal_strain), not by numbers copied here.
# About 2.2 hours on 2 idle cores; resumable: run it again with --resume to continue.
#   scripts/rate_check.sh [RUN=runs/cylindrical] [OUT=runs/cylindrical-rate] [--resume]
set -euo pipefail
bin=${SFSREPORT:-build/app/sfsreport}
run=${1:-runs/cylindrical}
out=${2:-runs/cylindrical-rate}
shift $(( $# > 1 ? 2 : $# ))
[ -f "$run/report.json" ] || { echo "rate_check: $run/report.json is missing: build the preset's run first" >&2; exit 1; }
"$bin" sweep -p cylindrical --vary driving.omega=0.005 --same-strain --jobs 1 -o "$out" "$@"
"$bin" report --compare "$run" "$out/member-1" -o "$out/compare"
/usr/bin/python3 - "$out/compare/compare.json" <<'PY'
import json, sys
w = json.load(open(sys.argv[1]))["width_profile"]
print(f'W(z) at Omega = 0.005 against 0.015: {w["within"]} of {w["compared"]} heights within {100 * w["tolerance"]:.0f} %'
      f' (largest gap {100 * (w["max_relative_difference"] or 0):.1f} %)')
for h in w["heights"]:
    print(f'  z {h["z"]:6.2f}   W {h["a"]:.3f} ± {h["a_err"] or 0:.3f}   slow {h["b"]:.3f} ± {h["b_err"] or 0:.3f}   '
          f'gap {100 * h["relative_difference"]:+.1f} ± {100 * (h["relative_difference_err"] or 0):.1f} %   '
          f'{"within" if h["within"] else "outside"}')
PY
