"""Dataset importers: one module per format behind one registry (`IMPORTERS`, `detect`, `load`).

Each module declares `NAME`, `SUMMARY`, `OPTIONS` (its import options, `base.Option`), `detect(path)` and
`load(path, start_stamp=0.0, **options) -> base.Recording`. Adding a format is one new module and one line
in `_MODULES`; `tools/import_data.py` derives its help and options from `IMPORTERS`.
"""

from __future__ import annotations

from pathlib import Path
from types import ModuleType
from typing import Any

from uav_attitude_est.data.importers import broad, dfjimu, euroc, justa, px4
from uav_attitude_est.data.importers.base import Option, Recording

_MODULES = (broad, dfjimu, justa, px4, euroc)
IMPORTERS: dict[str, ModuleType] = {m.NAME: m for m in _MODULES}

__all__ = ["IMPORTERS", "Option", "Recording", "detect", "load", "options"]


def detect(path: str | Path) -> str:
    """The name of the first importer that recognises `path`."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"{path}: no such file or folder")
    for name, module in IMPORTERS.items():
        if module.detect(path):
            return name
    raise ValueError(f"not a recording of a known format ({', '.join(m.SUMMARY.split(' (')[0] for m in _MODULES)})")


def options() -> dict[str, tuple[Option, list[str]]]:
    """Every import option: name -> (option, the formats that take it)."""
    out: dict[str, tuple[Option, list[str]]] = {}
    for name, module in IMPORTERS.items():
        for option in module.OPTIONS:
            out.setdefault(option.name, (option, []))[1].append(name)
    return out


def load(path: str | Path, start_stamp: float = 0.0, **given: Any) -> Recording:
    """Load a recording of any registered format (detected); options a format does not take are ignored."""
    path = Path(path)
    module = IMPORTERS[detect(path)]
    own = {o.name: given[o.name] for o in module.OPTIONS if given.get(o.name) is not None}
    return module.load(path, start_stamp, **own)
