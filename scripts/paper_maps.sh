#!/usr/bin/env bash
# The paper's Figs. 6, 7 (WS and JS maps, planar and spatial model) and Fig. 15 (n_b sweep), from scratch,
# into OUT (default out/paper_maps); ~6 min on 2 cores. Re-running reuses saved maps. ROBOT defaults to the
# paper's literal Eq. 15 (rfrfr_paper_eq15), which is what reproduces the paper's figures; ROBOT=rfrfr_prototype
# draws the same figures for the default robot, whose reference model the detailed engines confirm.
#   [ROBOT=NAME|FILE] ./scripts/paper_maps.sh [OUT] [GRID]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/paper_maps}
GRID=${2:-200}
ROBOT=${ROBOT:-rfrfr_paper_eq15}
CPR=".venv/bin/cpr-sim"
for model in planar spatial; do
  $CPR workspace --robot "$ROBOT" --space ws --model $model --grid "$GRID" --out "$OUT/ws_$model" --quiet
  $CPR workspace --robot "$ROBOT" --space js --model $model --grid "$GRID" --out "$OUT/js_$model" \
    --zoom-sigma -150 --quiet
done
$CPR workspace --redraw "$OUT"/ws_planar "$OUT"/js_planar "$OUT"/ws_spatial "$OUT"/js_spatial \
  --out "$OUT/fig6_fig7.png"
$CPR sweep --robot "$ROBOT" --nb 8 16 24 32 50 64 --out "$OUT/sweep" --quiet
echo "figures: $OUT/fig6_fig7.png, $OUT/js_*/js_*_region2.png, $OUT/sweep/"
