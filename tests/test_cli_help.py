"""``--help`` of every command explains every option once: a help text for each, its default stated once."""

from __future__ import annotations

import argparse
import re

import pytest

from cpr_sim.cli import build_parser, main


def _subparsers():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


@pytest.mark.parametrize("name", sorted(_subparsers()))
def test_every_option_is_explained_and_its_default_said_once(name, capsys):
    sp = _subparsers()[name]
    assert sp.description, f"{name}: no description"
    for action in sp._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, f"{name} {action.option_strings or action.dest}: no help text"
    assert main([name, "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: None)" not in text
    doubled = re.findall(r"\(default[^()]*\) \(default[^()]*\)", text)
    assert not doubled, doubled
