#!/usr/bin/env bash
# The paper's Figs. 6, 7 (WS and JS maps, planar and spatial model) and Fig. 15 (n_b sweep), from scratch,
# into OUT (default out/paper_maps); ~6 min on 2 idle cores. Re-running reuses saved maps.
#   [ROBOT=NAME|FILE] [CPR=...] [FIGURE_FORMAT="svg pdf"] ./scripts/paper_maps.sh [OUT] [GRID]
# Environment: ROBOT (default rfrfr_paper_eq15, the paper's literal Eq. 15, which is what reproduces the
# paper's figures; ROBOT=rfrfr_prototype draws them for the default robot, whose reference model the detailed
# engines confirm), CPR (the cpr-sim command, default .venv/bin/cpr-sim), FIGURE_FORMAT (e.g. "svg pdf": the
# figures also in these formats beside the PNGs).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/paper_maps}
GRID=${2:-200}
ROBOT=${ROBOT:-rfrfr_paper_eq15}
CPR=${CPR:-.venv/bin/cpr-sim}
FMT=()
if [ -n "${FIGURE_FORMAT:-}" ]; then read -r -a FMT <<< "--figure-format $FIGURE_FORMAT"; fi
for model in planar spatial; do
  $CPR workspace --robot "$ROBOT" --space ws --model $model --grid "$GRID" --out "$OUT/ws_$model" --quiet "${FMT[@]}"
  $CPR workspace --robot "$ROBOT" --space js --model $model --grid "$GRID" --out "$OUT/js_$model" \
    --zoom-sigma -150 --quiet "${FMT[@]}"
done
$CPR workspace --redraw "$OUT"/ws_planar "$OUT"/js_planar "$OUT"/ws_spatial "$OUT"/js_spatial \
  --out "$OUT/fig6_fig7.png" "${FMT[@]}"
$CPR sweep --robot "$ROBOT" --nb 8 16 24 32 50 64 --out "$OUT/sweep" --quiet "${FMT[@]}"
echo "figures: $OUT/fig6_fig7.png, $OUT/js_*/js_*_region2.png, $OUT/sweep/"
