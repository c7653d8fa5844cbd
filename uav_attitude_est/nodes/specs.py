"""ROS parameter specifications of the nodes, without rclpy: names, defaults, units, ranges, checks.

The filter parameters come from the core's records (`uav_attitude_est.core.modes`): one ROS
parameter per field of every mode, common fields top-level and the others `<mode>.<field>`, so
one params file can carry all modes. Node-level parameters (`mode`, `frame_id`, ...) are listed
by each node. The same checks run in the live nodes (start-up and run-time sets) and in the
offline replay, so both accept and refuse the same values with the same messages. The range and
choice check is the core's (`core.params.Rule.check`, one wording); a spec adds only ROS's type
strictness (a DOUBLE refuses an integer).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from uav_attitude_est.core import modes
from uav_attitude_est.core.modes import make_params, params_class
from uav_attitude_est.core.params import (
    COMMON_FIELDS,
    CommonParams,
    ParameterError,
    Rule,
    ros_parameter_name,
    rule_of,
)
from uav_attitude_est.data.topics import IMU_INPUT, WORLD_FRAME_ID


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: name, default (its type sets the ROS type), description and limits."""

    name: str
    default: Any
    description: str
    rule: Rule = Rule(finite=False)  # node parameters may be infinite: a time window may be open (.inf)
    read_only: bool = False

    @property
    def kind(self) -> str:
        """'string', 'double', 'integer', 'bool' or 'double_array' (the ROS parameter type)."""
        if isinstance(self.default, bool):
            return "bool"
        if isinstance(self.default, str):
            return "string"
        if isinstance(self.default, int):
            return "integer"
        if isinstance(self.default, float):
            return "double"
        return "double_array"

    @property
    def full_description(self) -> str:
        """Description with unit, allowed values and whether it changes at run time."""
        text = self.description
        if self.rule.unit:
            text += f" [{self.rule.unit}]"
        allowed = self.allowed()
        if allowed:
            text += f"; {allowed}"
        if self.read_only:
            text += "; read at start-up only"
        return text

    def allowed(self) -> str:
        """The constraint in words, e.g. "> 0", "one of 'a', 'b'", "a list of 3 floating-point numbers"."""
        return self.rule.allowed()

    def check(self, value: Any) -> Any:
        """The value as the node uses it (lists of floats for arrays); ParameterError naming the parameter.

        Types are as strict as rclpy's: a DOUBLE parameter refuses an integer (write 9.0, not 9);
        the range and choices are checked by the core's `Rule.check`.
        """
        kind = self.kind
        if kind == "double_array":
            values = list(value) if isinstance(value, (list, tuple)) or hasattr(value, "tolist") else None
            if values is not None and not all(isinstance(v, float) for v in values):
                raise ParameterError(self.name, value, f"must be {self.allowed()} (write 0.0, not 0)")
        elif kind == "double":
            if isinstance(value, bool) or not isinstance(value, float):
                raise ParameterError(self.name, value, "must be a floating-point number (write 1.0, not 1)")
        elif kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(self.name, value, "must be an integer")
        elif kind == "bool":
            if not isinstance(value, bool):
                raise ParameterError(self.name, value, "must be true or false")
            return value
        elif not isinstance(value, str):
            raise ParameterError(self.name, value, "must be a string")
        elif self.rule.choices is None:
            return value  # any string
        checked = self.rule.check(self.name, value)
        return [float(v) for v in checked] if kind == "double_array" else checked


def _field_spec(name: str, f: dataclasses.Field) -> ParamSpec:
    default = list(f.default) if isinstance(f.default, tuple) else f.default
    return ParamSpec(name, default, f.metadata["description"], rule_of(f))


def filter_specs(fields: Iterable[str] | None = None) -> list[ParamSpec]:
    """One spec per filter parameter of every mode (common fields once), or only the common `fields` named."""
    specs: dict[str, ParamSpec] = {}
    for mode in modes.names():
        for f in dataclasses.fields(params_class(mode)):
            name = ros_parameter_name(mode, f.name)
            if name not in specs and (fields is None or f.name in fields):
                specs[name] = _field_spec(name, f)
    return list(specs.values())


def check_all(specs: Iterable[ParamSpec], values: Mapping[str, Any]) -> dict[str, Any]:
    """Every spec's value checked (defaults where `values` has none); ValueError on the first bad one."""
    return {s.name: s.check(values[s.name]) if s.name in values else s.check(s.default) for s in specs}


def filter_params(values: Mapping[str, Any]) -> dict[str, CommonParams]:
    """The parameter record of every mode from ROS parameter values; errors name the ROS parameter."""
    records = {}
    for mode in modes.names():
        fields = {f.name: values[ros_parameter_name(mode, f.name)] for f in dataclasses.fields(params_class(mode))}
        try:
            records[mode] = make_params(mode, **fields)
        except ParameterError as exc:
            raise exc.renamed(ros_parameter_name(mode, exc.parameter)) from None
    return records


def common_params(values: Mapping[str, Any]) -> CommonParams:
    """The common fields (imu_frame, gravity, accel_bias, gyro_bias) as a checked record."""
    return CommonParams(**{name: values[name] for name in COMMON_FIELDS if name in values})


def mode_spec(default: str = "batista") -> ParamSpec:
    """The `mode` parameter: which filter runs."""
    return ParamSpec("mode", default, "filter: " + ", ".join(modes.names()), Rule(choices=modes.names()))


def frame_id_spec(topic: str) -> ParamSpec:
    """The `frame_id` parameter: header frame of an orientation topic (the world frame it rotates into)."""
    return ParamSpec(
        "frame_id",
        WORLD_FRAME_ID,
        f"frame_id of {topic}: the gravity-aligned (z up) frame the quaternion rotates IMU vectors into; "
        "the other outputs keep the input's frame_id (IMU axes)",
    )


def reliability_specs() -> list[ParamSpec]:
    """QoS of the IMU (imu/data_raw) subscription: reliability and history depth, read at start-up."""
    return [
        ParamSpec(
            "reliability",
            "best_effort",
            f"QoS reliability of the {IMU_INPUT} subscription (sensor-data QoS by default)",
            Rule(choices=("best_effort", "reliable")),
            read_only=True,
        ),
        ParamSpec(
            "qos_depth",
            5,
            f"QoS history depth of the {IMU_INPUT} subscription",
            Rule(minimum=1, maximum=100000),
            read_only=True,
        ),
    ]
