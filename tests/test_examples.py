"""The example notebook (docs/examples/quickstart.py, cells marked `# %%`) runs top to bottom."""

import runpy
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from cpr_sim.maps.boundaries import REGIONS

STABLE = next(code for code, name in REGIONS.items() if name == "stable")

EXAMPLE = Path(__file__).resolve().parents[1] / "docs" / "examples" / "quickstart.py"


def test_quickstart_runs_and_returns_figures():
    ns = runpy.run_path(str(EXAMPLE), run_name="__main__")
    assert ns["eq"].success
    assert isinstance(ns["fig"], Figure)
    # the map cell flooded a real map: stable nodes and at least one boundary curve
    assert np.count_nonzero(ns["wmap"].regions == STABLE) > 0
    assert ns["wmap"].curves, "the small JS map should carry boundary curves"
    # the ramp opens the clamps past TL: the reference model loses stability on the way
    assert ns["history"].events, ns["history"].message
    # short summaries, not pages of arrays
    assert len(repr(ns["eq"])) < 400 and len(repr(ns["a"])) < 400
