"""The README's parameter tables, generated from the parameter specs (and so from the core's records).

    python -m uav_attitude_est.tools.readme_tables README.md

rewrites every block between `<!-- parameters: NODE -->` and `<!-- end parameters -->`; a test
checks that the README holds what this generates.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from uav_attitude_est.nodes import imu_characterizer, inclinometer, kf_handler
from uav_attitude_est.nodes.specs import ParamSpec

SPECS_BY_NODE: dict[str, list[ParamSpec]] = {
    "kf_estimator": kf_handler.SPECS,
    "inclinometer": inclinometer.SPECS,
    "imu_characterizer": imu_characterizer.SPECS,
}
BLOCK = re.compile(r"(<!-- parameters: (\w+) -->\n)(.*?)(<!-- end parameters -->)", re.DOTALL)


def _default(spec: ParamSpec) -> str:
    value = spec.default
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return f"`{value}`" if isinstance(value, str) else str(value)


def parameter_table(specs: list[ParamSpec]) -> str:
    """A markdown table: name, type, default, unit, allowed values, whether it changes at run time, description."""
    rows = ["| parameter | type | default | unit | allowed | at run time | description |", "| --- " * 7 + "|"]
    for s in specs:
        description = s.description.replace("|", "\\|")
        allowed = s.allowed().replace("|", "\\|") or "any"
        run_time = "no (start-up)" if s.read_only else "yes"
        rows.append(
            f"| `{s.name}` | {s.kind} | {_default(s)} | {s.rule.unit or '-'} | {allowed} | {run_time} | {description} |"
        )
    return "\n".join(rows) + "\n"


def render(text: str) -> str:
    """The text with every parameter block regenerated."""

    def block(match: re.Match) -> str:
        return match.group(1) + parameter_table(SPECS_BY_NODE[match.group(2)]) + match.group(4)

    return BLOCK.sub(block, text)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    path = Path(argv[0] if argv else "README.md")
    path.write_text(render(path.read_text()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
