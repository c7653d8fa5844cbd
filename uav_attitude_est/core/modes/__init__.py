"""The registry of filter modes: one module per mode, one line here (`_BUILT_IN`).

Each mode module exports `SPEC`, a `ModeSpec` (contract.py) declaring everything about the mode:
its parameter record, state, scratch and parameter records, compiled step/read/batch, how sensor
statistics become its noise parameters, and what the report draws of it. Everything that lists
modes (batch API, node parameters and `mode` choices, params files, characterizer, report, the
`replay --mode` choices; the launch file's `mode` choices are checked against it by a test) reads
`names()` and `get()`. `register()` adds a mode at run time (a test registers a toy mode).
"""

from __future__ import annotations

import dataclasses
from typing import Any

from uav_attitude_est.core.modes import augmented, batista, scalar
from uav_attitude_est.core.modes.contract import ModeSpec
from uav_attitude_est.core.params import SEED_FILTER_COMMON, CommonParams, ParameterError

_BUILT_IN = (scalar.SPEC, augmented.SPEC, batista.SPEC)
_REGISTRY: dict[str, ModeSpec] = {spec.name: spec for spec in _BUILT_IN}

BUILT_IN_MODES = tuple(spec.name for spec in _BUILT_IN)


def register(spec: ModeSpec) -> None:
    """Add a mode (refused if its name is taken): from then on every lister of modes shows it."""
    if spec.name in _REGISTRY:
        raise ValueError(f"mode {spec.name!r} is registered already")
    _REGISTRY[spec.name] = spec


def names() -> tuple[str, ...]:
    """The registered modes, in registration order."""
    return tuple(_REGISTRY)


def get(mode: str) -> ModeSpec:
    """The spec of `mode`; ParameterError naming the registered modes otherwise."""
    try:
        return _REGISTRY[mode]
    except KeyError:
        raise ParameterError("mode", mode, f"must be one of {', '.join(map(repr, names()))}") from None


def params_class(mode: str) -> type[CommonParams]:
    """The parameter record of a mode; ParameterError naming the registered modes otherwise."""
    return get(mode).params


def make_params(mode: str, **values: Any) -> CommonParams:
    """Validated parameters of `mode`; unknown names are refused with the list of known ones."""

    cls = params_class(mode)
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown} for mode {mode!r}; known: {sorted(known)}")
    return cls(**values)


def seed_filter_params(mode: str) -> dict[str, Any]:
    """The parameter values that switch every issue-8 choice off: the mode is then the seed's
    filter as it was before (trapezoidal gyro interval, raw accelerometer, former noise defaults)."""
    return {**SEED_FILTER_COMMON, **dict(get(mode).seed_filter)}
