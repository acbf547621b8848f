"""Independent solutions the models are checked against (they share no code with the models they check).

* :mod:`.elastica` — the planar cantilever elastica by shooting, and Mattiasson's classical tip-load table;
* :mod:`.shooting` — planar CPRs as Kirchhoff rods integrated with scipy and closed by ``scipy.optimize.root``;
* :mod:`.kirchhoff` — one spatial Kirchhoff rod under 3-D dead point forces, by shooting on the clamp moment.
"""
