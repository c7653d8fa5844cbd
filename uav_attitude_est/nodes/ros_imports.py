"""The ROS message type support a node loads, without ROS's message code generator.

Every generated message class loads its C type support, at the node's first publisher or
subscription of that type (rclpy's parameter events are the first), through
`from rosidl_generator_py import import_type_support`. That runs rosidl_generator_py's
`__init__`, which also imports the package's code generator (`generate_py`, what `colcon build`
runs to write the message classes) and with it ROS's IDL parser and its grammar library, lark:
0.03-0.04 s of CPU of every node start on a slow machine, for code no node runs (issue 9,
BENCHMARKS.md "Session 8: warm start").

`defer_code_generator()` makes that package's module as its `__init__` would, the type support
import (its `import_type_support_impl`, a file of its own) loaded at once and the code generator
on first use: `rosidl_generator_py.generate_py` imports it then, so it works as always
(test_package_layout.py). If the package is not laid out so (another ROS), nothing is done and
its `__init__` runs as usual.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from typing import Any

ROS_GENERATOR = "rosidl_generator_py"


def _generator_attribute(name: str) -> Any:
    """Module `__getattr__` (PEP 562) of rosidl_generator_py: its code generator, imported on first use."""
    if name != "generate_py":
        raise AttributeError(f"module {ROS_GENERATOR!r} has no attribute {name!r}")
    from rosidl_generator_py.generate_py_impl import generate_py

    sys.modules[ROS_GENERATOR].generate_py = generate_py
    return generate_py


def defer_code_generator() -> None:
    """Put rosidl_generator_py in `sys.modules` with its type support import, not its code generator."""
    if ROS_GENERATOR in sys.modules:
        return
    spec = importlib.util.find_spec(ROS_GENERATOR)
    if spec is None or not spec.submodule_search_locations:
        return
    package = importlib.util.module_from_spec(spec)
    sys.modules[ROS_GENERATOR] = package
    try:
        impl = importlib.import_module(f"{ROS_GENERATOR}.import_type_support_impl")
        package.import_type_support = impl.import_type_support
    except Exception:  # noqa: BLE001 - not the layout this expects: the package's own __init__, as usual
        del sys.modules[ROS_GENERATOR]
        sys.modules.pop(f"{ROS_GENERATOR}.import_type_support_impl", None)
        return
    package.__all__ = ["import_type_support"]
    package.__getattr__ = _generator_attribute
