"""The motion layer: symbolic actions -> grasps, IK, Cartesian lines and OMPL joint-space queries."""

import tamp_cli._pybullet  # noqa: F401  (PyBullet without its banner, before any submodule imports it)
