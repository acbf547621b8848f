"""The reference model's compiled (numba) kernels, each beside the numpy twin the tests compare it with.

* :mod:`.planar`, :mod:`.spatial` — one rod's kinematics with exact first and second derivatives;
* :mod:`.assembly` — one leg's and the platform's energy / constraint contributions;
* :mod:`.newton` — the whole FGSP/IGSP Newton iteration in one call;
* :mod:`.stability` — the per-node linearisation of the maps (:func:`cpr_sim.energy.stability.measures`);
* :mod:`.cache` — keeps numba's on-disk cache consistent across kernels that compile each other in.
"""
