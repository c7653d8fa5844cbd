"""Subprocesses of the tests: installed executables and `python -m uav_attitude_est` commands, output watched."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path


def executable(name: str) -> str:
    """An installed console script (next to this Python first, as `pip install -e .` puts it)."""
    beside = Path(sys.executable).parent / name
    found = str(beside) if beside.exists() else shutil.which(name)
    assert found, f"executable {name!r} is not installed (pip install -e .)"
    return found


def cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "uav_attitude_est", *args]


class Process:
    """A running subprocess whose combined output is collected line by line."""

    def __init__(
        self,
        argv: list[str],
        cwd: Path | None = None,
        ignore_sigint: bool = False,
        env: dict[str, str] | None = None,
        new_session: bool = False,
    ) -> None:
        """`ignore_sigint`: start it as a shell starts a background job (SIGINT ignored);
        `new_session`: in a process group of its own, which `interrupt_group` signals as a terminal's Ctrl-C does."""
        self.argv = argv
        self.popen = subprocess.Popen(
            argv,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            text=True,
            cwd=cwd,
            env=env,
            start_new_session=new_session,
            preexec_fn=(lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)) if ignore_sigint else None,
        )
        self.lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self.lines.append(line.rstrip("\n"))

    @property
    def output(self) -> str:
        return "\n".join(self.lines)

    def wait_for_line(self, text: str, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(text in line for line in self.lines):
                return
            if self.popen.poll() is not None:
                self._reader.join(2.0)
                if any(text in line for line in self.lines):
                    return
                raise AssertionError(f"{self.argv[0]} exited {self.popen.returncode} before {text!r}:\n{self.output}")
            time.sleep(0.05)
        raise AssertionError(f"no {text!r} from {self.argv} within {timeout} s:\n{self.output}")

    def interrupt_group(self, timeout: float = 20.0) -> int:
        """SIGINT to its whole process group (a Ctrl-C in its terminal), wait for the exit; the exit code."""
        if self.popen.poll() is None:
            os.killpg(self.popen.pid, signal.SIGINT)
        return self.stop(timeout=timeout)

    def stop(self, sig: int = signal.SIGINT, timeout: float = 20.0) -> int:
        """Send `sig`, wait for the exit; the exit code."""
        if self.popen.poll() is None:
            self.popen.send_signal(sig)
        try:
            code = self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait()
            raise AssertionError(f"{self.argv} did not stop on signal {sig}:\n{self.output}") from None
        self._reader.join(2.0)
        return code
