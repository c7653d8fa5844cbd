"""Outputs written whole or not at all: built under a temporary name beside the final one, renamed when complete.

A command killed part-way (even by SIGKILL, when no clean-up can run) leaves no partial output under the
name asked for, so the next run is neither misled nor blocked: it finds the staging folder of the killed
run (`.NAME.partial-PID`, its process gone) and removes it, or, for a recording (not reproducible), keeps
it and says where it is. An existing output is replaced only with `force`, and only if it is of the kind
the command writes; an input is never an output, with `force` or not.

Plain standard library: the nodes (characterizer YAML) use it as well as the bag tools.
"""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Callable, Iterable
from pathlib import Path

STAGING_MARK = ".partial-"


class OutputError(Exception):
    """An output that may not be written as asked (exists, is an input, ...); the message names it."""


def is_bag(path: Path) -> bool:
    """A rosbag2 bag: a directory with metadata.yaml or a storage file, or a bare .mcap / .db3 file."""
    if path.is_dir():
        return (path / "metadata.yaml").exists() or any(path.glob("*.mcap")) or any(path.glob("*.db3"))
    return path.suffix in (".mcap", ".db3")


def _overlap(a: Path, b: Path) -> bool:
    a, b = a.resolve(), b.resolve()
    return a == b or a in b.parents or b in a.parents


def check_output(
    path: str | Path,
    force: bool = False,
    inputs: Iterable[str | Path] = (),
    replaceable: Callable[[Path], bool] = lambda p: p.is_file(),
    what: str = "output",
) -> Path:
    """The output path, checked: not an input (nor inside one, nor holding one), new unless `force`,
    and with `force` only of the kind `replaceable` accepts (a command never deletes a folder it did not write)."""
    path = Path(path)
    for source in inputs:
        if _overlap(path, Path(source)):
            raise OutputError(f"{what} {str(path)!r} is (or holds, or is inside) the input {str(source)!r}: refused")
    if path.exists() or path.is_symlink():
        if not force:
            raise OutputError(f"{what} {str(path)!r} exists already (use --force to replace it)")
        if not replaceable(path):
            raise OutputError(f"{what} {str(path)!r} exists and is not a {what}: not replaced, even with --force")
    return path


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def stale_stagings(path: Path) -> list[Path]:
    """Staging folders of `path` left by runs whose process is gone (killed before they finished)."""
    stale = []
    for candidate in path.parent.glob(f".{path.name}{STAGING_MARK}*"):
        pid = candidate.name.rpartition(STAGING_MARK)[2]
        if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
            stale.append(candidate)
    return stale


def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


class StagedOutput:
    """An output under construction: write to `target` (a file or folder, not yet created, named like
    `path`, inside `.NAME.partial-PID` beside it), then `commit()` to rename it to `path`, or `discard()`.

    `keep_stale`: leave the staging folders of killed runs where they are (and name them on stderr)
    instead of removing them (for recordings, which cannot be made again).
    """

    def __init__(
        self,
        path: str | Path,
        force: bool = False,
        inputs: Iterable[str | Path] = (),
        replaceable: Callable[[Path], bool] = lambda p: p.is_file(),
        what: str = "output",
        keep_stale: bool = False,
    ) -> None:
        self.path = check_output(path, force, inputs, replaceable, what)
        self.force, self.what = force, what
        for stale in stale_stagings(self.path):
            if keep_stale:
                print(f"{what} {str(self.path)!r}: a killed run left {str(stale)!r} (kept)", file=sys.stderr)
            else:
                _remove(stale)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.staging = self.path.parent / f".{self.path.name}{STAGING_MARK}{os.getpid()}"
        _remove(self.staging)  # left by an earlier output of this process that could not clean up
        self.staging.mkdir()
        self.target = self.staging / self.path.name

    def commit(self) -> Path:
        """Move the finished target to `path` (an existing one, allowed by `force`, is replaced)."""
        try:
            if not (self.target.exists() or self.target.is_symlink()):
                raise OutputError(f"{self.what} {str(self.path)!r}: nothing was written")
            exists = self.path.exists() or self.path.is_symlink()
            if exists and not self.force:
                raise OutputError(f"{self.what} {str(self.path)!r} appeared while it was being written: not replaced")
            if exists and self.target.is_dir():
                # A folder cannot be renamed over another: the old one steps aside into the staging folder.
                self.path.rename(self.staging / (self.path.name + ".replaced"))
            os.replace(self.target, self.path)
        finally:
            self.discard()
        return self.path

    def discard(self) -> None:
        """Remove the staging folder (and whatever was written there)."""
        _remove(self.staging)

    def __enter__(self) -> Path:
        return self.target

    def __exit__(self, exc_type: type[BaseException] | None, *rest: object) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.discard()


def write_text_file(
    path: str | Path, text: str, force: bool = True, inputs: Iterable[str | Path] = (), what: str = "file"
) -> Path:
    """Write a text file whole or not at all (a reader never sees half of it)."""
    with StagedOutput(path, force, inputs, what=what) as target:
        target.write_text(text)
    return Path(path)
