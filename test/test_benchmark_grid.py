"""benchmarks/grid.py: the rule that chooses a mode's defaults, and its tie-break."""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from grid import TIE, choose, worst_ratio  # noqa: E402

pytestmark = pytest.mark.core

VQF = {"a": {"r1": 1.0, "r2": 1.0}, "b": {"r1": 2.0}}


def _row(name, a, b):
    return {"params": {"name": name}, "errors": {"a": {"r1": a, "r2": a}, "b": {"r1": 2.0 * b}}}


def test_the_lowest_worst_ratio_wins_outside_a_tie():
    rows = [_row("even", 0.95, 0.95), _row("lopsided", 0.90, 0.97)]
    assert worst_ratio(rows[0], VQF, ["a", "b"]) == pytest.approx(0.95)
    assert choose(rows, VQF, ["a", "b"])["params"]["name"] == "even"


def test_worst_ratios_within_the_tie_are_broken_by_the_mean_ratio():
    # worst ratios 0.9636 and 0.9636 + TIE / 2 (a tie), means 0.944 and 0.91: the second
    rows = [_row("first", 0.9636, 0.925), _row("better elsewhere", 0.9636 + TIE / 2, 0.86)]
    assert choose(rows, VQF, ["a", "b"])["params"]["name"] == "better elsewhere"
    # a worst ratio worse by more than TIE is not a tie, however good the rest
    rows[1] = _row("better elsewhere", 0.9636 + 2 * TIE, 0.5)
    assert choose(rows, VQF, ["a", "b"])["params"]["name"] == "first"


def test_only_eligible_settings_are_chosen():
    rows = [_row("ineligible", 0.5, 0.5), _row("eligible", 0.9, 0.9)]
    chosen = choose(rows, VQF, ["a", "b"], eligible=lambda row: row["params"]["name"] == "eligible")
    assert chosen["params"]["name"] == "eligible"
