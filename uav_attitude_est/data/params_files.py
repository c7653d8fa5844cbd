"""ROS params files (the rcl YAML format): write one for a node, read what one gives a node.

Plain pyyaml, no rclpy: the nodes (characterizer output), `replay` and the config generator share it.
"""

from __future__ import annotations

import difflib
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import yaml


class UnknownParameterWarning(UserWarning):
    """A params file (or command line) sets parameters the node does not have: a typo, most often."""


# Parameters every rclpy node has besides its own (an override of them is not a typo).
ROS_PARAMETERS = ("use_sim_time", "start_type_description_service")


def unknown_parameters(names: Iterable[str], known: Iterable[str]) -> str | None:
    """None if every name is known; else the sentence that names the others (with the nearest known
    name, as a typo's likely fix)."""
    known = [*known, *ROS_PARAMETERS]
    unknown = sorted(n for n in set(names) - set(known) if not n.startswith("qos_overrides."))  # rclpy's own
    if not unknown:
        return None
    parts = []
    for name in unknown:
        close = difflib.get_close_matches(name, known, n=1)
        parts.append(f"{name!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
    return f"unknown parameter(s), ignored: {', '.join(parts)}"


class _ParamsDumper(yaml.SafeDumper):
    """Block mappings, inline lists, no anchors/aliases (the rcl params parser has none)."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


_ParamsDumper.add_representer(
    list, lambda dumper, value: dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=True)
)


def nested(values: dict[str, Any]) -> dict[str, Any]:
    """Dotted ROS parameter names as nested mappings (`batista.accel_noise` -> batista: {accel_noise})."""
    tree: dict[str, Any] = {}
    for name, value in values.items():
        *parents, leaf = name.split(".")
        node = tree
        for parent in parents:
            node = node.setdefault(parent, {})
        node[leaf] = value
    return tree


def params_yaml(node_key: str, values: Mapping[str, Any]) -> str:
    """A ROS params file for `node_key` ('/**' for every node) with these values (dotted names nested)."""
    tree = {node_key: {"ros__parameters": nested(dict(values))}}
    return yaml.dump(tree, Dumper=_ParamsDumper, sort_keys=False, default_flow_style=False)


def _flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def load_params_file(path: str | Path, node_name: str, known: Iterable[str] | None = None) -> dict[str, Any]:
    """Parameter values a ROS params file gives `node_name` (entries `/**`, `node_name`, `/node_name`).

    Entries apply in file order, later ones overriding earlier ones; nested keys become dotted
    names (`batista: {accel_noise: 0.1}` is `batista.accel_noise`). With `known` (the node's parameter
    names), the others are named in an `UnknownParameterWarning`, as the node logs them. Values are
    not checked here: the node's specs check them (a wrong type names the parameter and its type).
    """
    try:
        tree = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"params file {str(path)!r}: cannot be read: {exc}") from None
    if not isinstance(tree, Mapping):
        raise ValueError(f"params file {str(path)!r}: expected a mapping of node names to 'ros__parameters'")
    values: dict[str, Any] = {}
    matched = False
    for key, entry in tree.items():
        if str(key).lstrip("/") not in ("**", node_name):
            continue
        if not isinstance(entry, Mapping) or not isinstance(entry.get("ros__parameters"), Mapping):
            raise ValueError(f"params file {str(path)!r}: entry {key!r} has no 'ros__parameters' mapping")
        values.update(_flatten(entry["ros__parameters"]))
        matched = True
    if not matched:
        raise ValueError(f"params file {str(path)!r}: no entry for '/**' or {node_name!r} (has {list(tree)})")
    problem = None if known is None else unknown_parameters(values, known)
    if problem:
        warnings.warn(f"params file {str(path)!r}: {problem}", UnknownParameterWarning, stacklevel=2)
    return values
