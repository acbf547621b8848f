"""Exudyn, imported on first use so that ``import cpr_sim.exudyn`` (and the CLI's ``--help``) stays light."""

from __future__ import annotations

from types import ModuleType

__all__ = ["exudyn_module", "item_interface"]


def exudyn_module() -> ModuleType:
    """The ``exudyn`` module."""
    import exudyn

    return exudyn


def item_interface() -> ModuleType:
    """``exudyn.itemInterface`` (the typed item classes)."""
    import exudyn.itemInterface as eii

    return eii
