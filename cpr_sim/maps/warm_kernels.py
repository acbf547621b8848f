"""Importing this module loads the compiled kernels a flood node needs (:func:`cpr_sim.maps.flood.warm_worker`).

It exists for its side effect: the fork server of the flood's worker pool
(:func:`cpr_sim.parallel.warm_context`, :func:`cpr_sim.maps.flood.flood_pool`)
imports it once, so every worker forked from the server starts with the
interpreter, numba and the kernels already loaded (seconds of start-up per
worker otherwise, measured in ``benchmarks/NOTES.md``). Nothing else imports it.
"""

from .flood import warm_worker

warm_worker()
