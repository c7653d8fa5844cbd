"""Bit-for-bit regression: `estimate()` and `replay` on the bundled bags give the outputs recorded in
test/data/regression_checksums.json (recorded before the issue 7 restructuring, by
`python test/regression_checksums.py --write`). A change that is meant to alter estimates (new
defaults) records them again, and says so in its commit."""

from __future__ import annotations

import json

import pytest
import regression_checksums as rc


@pytest.fixture(scope="module")
def recorded() -> dict:
    return json.loads(rc.RECORD.read_text())


@pytest.mark.core
def test_estimate_is_bit_for_bit_the_recorded(recorded: dict) -> None:
    assert rc.estimate_checksums() == recorded["estimate"]


@pytest.mark.ros
@pytest.mark.slow
def test_replay_outputs_are_bit_for_bit_the_recorded(recorded: dict, capsys: pytest.CaptureFixture) -> None:
    assert rc.replay_checksums(rc.replay_bags()) == recorded["replay"]
