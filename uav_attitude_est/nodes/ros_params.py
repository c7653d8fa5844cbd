"""rclpy glue for ParamSpecs: declare with descriptors, and guard run-time changes.

A node declares its specs, builds its configuration from the values with a checking function
(the same one the offline replay uses), and gets run-time changes through `ParameterGuard`:
a set that the checking function refuses is rejected (the old values stay, the reason names the
parameter); an accepted set is applied after rclpy has stored it.
"""

from __future__ import annotations

import re
from array import array
from collections.abc import Callable, Iterable
from typing import Any, Generic, TypeVar

import yaml
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.parameter import Parameter

from uav_attitude_est.data.params_files import unknown_parameters
from uav_attitude_est.nodes.specs import ParamSpec

_TYPES = {
    "string": ParameterType.PARAMETER_STRING,
    "double": ParameterType.PARAMETER_DOUBLE,
    "integer": ParameterType.PARAMETER_INTEGER,
    "bool": ParameterType.PARAMETER_BOOL,
    "double_array": ParameterType.PARAMETER_DOUBLE_ARRAY,
}

Config = TypeVar("Config")


class StartupError(Exception):
    """A node cannot start with the parameters it was given; the message says which and why."""


def descriptor(spec: ParamSpec) -> ParameterDescriptor:
    """ParameterDescriptor with description, unit, range (scalars) and allowed values."""
    d = ParameterDescriptor(
        name=spec.name,
        type=_TYPES[spec.kind],
        description=spec.full_description,
        additional_constraints=spec.allowed(),
        read_only=spec.read_only,
    )
    rule = spec.rule
    if spec.kind == "double" and (rule.minimum is not None or rule.maximum is not None):
        low = rule.minimum if rule.minimum is not None else float("-inf")
        high = rule.maximum if rule.maximum is not None else float("inf")
        d.floating_point_range = [FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]
    if spec.kind == "integer" and rule.minimum is not None:
        high = int(rule.maximum) if rule.maximum is not None else 2**31 - 1
        d.integer_range = [IntegerRange(from_value=int(rule.minimum), to_value=high, step=1)]
    return d


def plain(value: Any) -> Any:
    """A parameter value as the checks and messages see it: rclpy's array('d', ...) as a list."""
    return value.tolist() if isinstance(value, array) else value


def declare(node: Node, specs: Iterable[ParamSpec]) -> dict[str, Any]:
    """Declare every spec (overrides from the command line or params file apply); their values by name."""
    values = {}
    for spec in specs:
        try:
            parameter = node.declare_parameter(spec.name, spec.default, descriptor(spec))
        except ParameterException as exc:
            raise StartupError(_refusal(spec, str(exc).removesuffix(f": {spec.name}"))) from None
        values[spec.name] = plain(parameter.value)
    return values


_REFUSED_VALUE = re.compile(r"Invalid parameter value \((?P<v>.*?)\) for parameter|to '(?P<t>.*?)' of type")


def _refusal(spec: ParamSpec, reason: str) -> str:
    """The message of a value rclpy refused (range, type), in the words of `spec.check` when it can be."""
    found = _REFUSED_VALUE.search(reason)
    if found:
        try:
            spec.check(yaml.safe_load(found.group("v") or found.group("t")))
        except ValueError as exc:
            return str(exc)
        except yaml.YAMLError:
            pass
    allowed = spec.allowed() or f"a {spec.kind.replace('_', ' ')}"
    unit = f" [{spec.rule.unit}]" if spec.rule.unit else ""
    return f"parameter '{spec.name}': {reason}; allowed: {allowed}{unit}"


class ParameterGuard(Generic[Config]):
    """Checks every parameter set with `build(values) -> config`; applies accepted ones with `apply`."""

    def __init__(
        self,
        node: Node,
        values: dict[str, Any],
        build: Callable[[dict[str, Any]], Config],
        apply: Callable[[Config], None],
    ) -> None:
        self._node = node
        self._values = dict(values)
        self._build = build
        self._apply = apply
        self._pending: Config | None = None
        node.add_on_set_parameters_callback(self._check)
        node.add_post_set_parameters_callback(self._commit)

    def _check(self, parameters: list[Parameter]) -> SetParametersResult:
        candidate = dict(self._values)
        candidate.update({p.name: plain(p.value) for p in parameters if p.name in self._values})
        try:
            self._pending = self._build(candidate)
        except ValueError as exc:
            self._node.get_logger().warning(f"parameter change refused: {exc}")
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _commit(self, parameters: list[Parameter]) -> None:
        ours = {p.name: plain(p.value) for p in parameters if p.name in self._values}
        self._values.update(ours)
        config, self._pending = self._pending, None
        if config is not None and ours:  # not for parameters of rclpy's own (use_sim_time)
            self._apply(config)


def configure(
    node: Node,
    specs: Iterable[ParamSpec],
    build: Callable[[dict[str, Any]], Config],
    apply: Callable[[Config], None],
) -> tuple[Config, dict[str, Any]]:
    """Declare `specs`, build the node's configuration (StartupError if refused), guard run-time changes.

    Returns the configuration and the parameter values it was built from; accepted changes are
    passed to `apply` (the guard lives as long as the node, which holds its callbacks).
    """
    values = declare(node, specs)
    unknown = unknown_parameters(node._parameter_overrides, values)  # rclpy ignores them silently
    if unknown:
        node.get_logger().warning(unknown)
    try:
        config = build(values)
    except ValueError as exc:
        raise StartupError(str(exc)) from None
    ParameterGuard(node, values, build, apply)
    return config, values
