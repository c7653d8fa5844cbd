"""`python -m uav_attitude_est <command>`: the package's command line.

Each command lives in its own module under `uav_attitude_est.tools` with two functions,
`configure(parser)` and `run(args) -> int`; they are imported only when their command runs,
so `--help` and light commands do not pay for rclpy or matplotlib.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings

# command name -> (module under uav_attitude_est.tools, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "replay": ("replay", "run kf_estimator offline over a bag and write its outputs to a new bag"),
    "play": ("play", "publish a bag's messages on their topics at recorded timing"),
    "record": ("record", "record topics (serialized, as received) into a bag"),
    "simulate": ("simulate", "write synthetic bags of the seed's experiments with ground truth"),
    "import": ("import_data", "convert real recordings (BROAD, dfjimu, justa, PX4 ULog, EuRoC) to bags"),
    "evaluate": ("evaluate", "compare estimate topics of a bag with its reference orientation"),
    "report": ("report", "the seed report's figures (PNG) and one HTML page from a bag"),
    "tune": ("tune", "fit a mode's noise parameters to bags with a reference; write a kf_estimator params file"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="uav_attitude_est", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, (module, help_text) in COMMANDS.items():
        command_parser = sub.add_parser(name, help=help_text, description=help_text)
        command_parser.set_defaults(_module=module)
        # Arguments are configured lazily below, only for the command that runs.
    return parser


def _one_line_warning(message: Warning | str, category: type[Warning], *rest: object, **kwargs: object) -> None:
    """Warnings (a bag read in part, ...) as one line on stderr, without the source line."""
    print(f"warning: {message}", file=sys.stderr, flush=True)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    warnings.showwarning = _one_line_warning
    parser = build_parser()
    # Find the command first, then let its module add its own arguments.
    if argv and argv[0] in COMMANDS:
        module = importlib.import_module(f"uav_attitude_est.tools.{COMMANDS[argv[0]][0]}")
        command_parser = argparse.ArgumentParser(prog=f"uav_attitude_est {argv[0]}", description=COMMANDS[argv[0]][1])
        module.configure(command_parser)
        args = command_parser.parse_args(argv[1:])
        return int(module.run(args) or 0)
    parser.parse_args(argv)  # prints help or the usage error
    return 2


if __name__ == "__main__":
    sys.exit(main())
