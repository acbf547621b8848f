"""The reference model's compiled (numba) kernels, each beside the numpy twin the tests compare it with.

* :mod:`.planar`, :mod:`.spatial` — one rod's kinematics with exact first and second derivatives;
* :mod:`.assembly` — one leg's and the platform's energy / constraint contributions;
* :mod:`.newton` — the whole FGSP/IGSP Newton iteration in one call;
* :mod:`.stability` — the per-node linearisation of the maps (:func:`cpr_sim.energy.stability.measures`);
* :mod:`.flood` — the flood's per-chunk array work (Hermite predictions, comparing tasks);
* :mod:`.node` — one flood node (Newton, tangent, measures) in one call (:func:`cpr_sim.energy.stability.measured_newton`);
* :mod:`.cache` — where numba caches them (outside the package tree), keeping that cache consistent
  across kernels that compile each other in, and the one-line notice when they must compile.

Importing this package imports every kernel module while the cache directory is set
(:func:`.cache.kernel_cache_dir`), so that any later import finds them compiled or cached.
"""

from .cache import install_compile_notice, kernel_cache_dir

with kernel_cache_dir():
    from . import assembly, flood, newton, node, planar, spatial, stability  # noqa: F401
install_compile_notice()   # one line on stderr if a kernel must be compiled (a cache miss)
