"""A full run: task plan -> per-action motion -> physics execution -> monitoring/replanning -> verification."""

import tamp_cli._pybullet  # noqa: F401  (PyBullet without its banner, before any submodule imports it)
