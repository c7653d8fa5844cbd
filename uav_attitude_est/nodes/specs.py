"""ROS parameter specifications of the nodes, without rclpy: names, defaults, units, ranges, checks.

The filter parameters come from the core's records (`uav_attitude_est.core.params`): one ROS
parameter per field of every mode, common fields top-level and the others `<mode>.<field>`, so
one params file can carry all modes. Node-level parameters (`mode`, `frame_id`, ...) are listed
by each node. The same checks run in the live nodes (start-up and run-time sets) and in the
offline replay, so both accept and refuse the same values with the same messages.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from uav_attitude_est.core.params import (
    COMMON_FIELDS,
    MODES,
    CommonParams,
    ParameterError,
    make_params,
    params_class,
    ros_parameter_name,
)
from uav_attitude_est.data.topics import IMU_INPUT, WORLD_FRAME_ID


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: name, default (its type sets the ROS type), description and limits."""

    name: str
    default: Any
    description: str
    unit: str = ""
    minimum: float | None = None
    exclusive_minimum: bool = False
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None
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
        if self.unit:
            text += f" [{self.unit}]"
        allowed = self.allowed()
        if allowed:
            text += f"; {allowed}"
        if self.read_only:
            text += "; read at start-up only"
        return text

    def allowed(self) -> str:
        """The constraint in words, e.g. "> 0", "one of 'a', 'b'", "3 numbers"."""
        parts = []
        if self.choices is not None:
            parts.append("one of " + ", ".join(map(repr, self.choices)))
        if self.length is not None:
            parts.append(f"a list of {self.length} floating-point numbers")
        if self.minimum is not None:
            parts.append(f"{'>' if self.exclusive_minimum else '>='} {self.minimum:g}")
        if self.maximum is not None:
            parts.append(f"<= {self.maximum:g}")
        return ", ".join(parts)

    def check(self, value: Any) -> Any:
        """The value as the node uses it (lists of floats for arrays); ValueError naming the parameter.

        Types are as strict as rclpy's: a DOUBLE parameter refuses an integer (write 9.0, not 9).
        """
        where = f"parameter '{self.name}' = {value!r}"
        kind = self.kind
        if kind == "double_array":
            values = list(value) if isinstance(value, (list, tuple)) or hasattr(value, "tolist") else None
            if values is None or (self.length is not None and len(values) != self.length):
                raise ValueError(f"{where}: must be {self.allowed()}")
            if not all(isinstance(v, float) for v in values):
                raise ValueError(f"{where}: must be {self.allowed()} (write 0.0, not 0)")
            checked = [float(v) for v in values]
        elif kind == "double":
            if isinstance(value, bool) or not isinstance(value, float):
                raise ValueError(f"{where}: must be a floating-point number (write 1.0, not 1)")
            checked = [value]
        elif kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ValueError(f"{where}: must be an integer")
            checked = [value]
        elif kind == "bool":
            if not isinstance(value, bool):
                raise ValueError(f"{where}: must be true or false")
            return value
        else:
            if not isinstance(value, str):
                raise ValueError(f"{where}: must be a string")
            if self.choices is not None and value not in self.choices:
                raise ValueError(f"{where}: must be {self.allowed()}")
            return value
        for v in checked:
            low_bad = self.minimum is not None and (v <= self.minimum if self.exclusive_minimum else v < self.minimum)
            high_bad = self.maximum is not None and v > self.maximum
            if math.isnan(v) or low_bad or high_bad:
                raise ValueError(f"{where}: must be {self.allowed()}" + (f" [{self.unit}]" if self.unit else ""))
        return checked if kind == "double_array" else checked[0]


def _field_spec(name: str, f: dataclasses.Field) -> ParamSpec:
    meta = f.metadata
    default = f.default
    return ParamSpec(
        name=name,
        default=list(default) if isinstance(default, tuple) else default,
        description=meta["description"],
        unit=meta["unit"],
        minimum=meta["minimum"],
        exclusive_minimum=meta["exclusive_minimum"],
        choices=meta["choices"],
        length=meta["length"],
    )


def filter_specs(fields: Iterable[str] | None = None) -> list[ParamSpec]:
    """One spec per filter parameter of every mode (common fields once), or only the common `fields` named."""
    specs: dict[str, ParamSpec] = {}
    for mode in MODES:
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
    for mode in MODES:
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
    return ParamSpec("mode", default, "filter: " + ", ".join(MODES), choices=MODES)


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
            choices=("best_effort", "reliable"),
            read_only=True,
        ),
        ParamSpec(
            "qos_depth",
            5,
            f"QoS history depth of the {IMU_INPUT} subscription",
            minimum=1,
            maximum=100000,
            read_only=True,
        ),
    ]
