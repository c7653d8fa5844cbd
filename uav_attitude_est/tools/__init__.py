"""The command line, `python -m uav_attitude_est <command>` (`cli`), one module per command, and the
generators of the README tables and config/ files. May import every other layer.
"""
