"""Physics execution of planned segments in an execution world (PyBullet DIRECT, 240 Hz).

Modules (import them directly; this package imports nothing so that ``tamp --help`` stays fast):

* :mod:`.executor` — :class:`~.executor.PhysicsExecutor`: track segments, grasp, release, monitor.
* :mod:`.profile` — time parameterization of joint paths within velocity/acceleration limits.
* :mod:`.gripper` — closing on an object, the hand–object fixed constraint, releasing.
* :mod:`.contacts` — unplanned-contact rules and records.
* :mod:`.coverage` — the wipe coverage grid.
* :mod:`.results` — typed per-segment and whole-run outcomes.
* :mod:`.settings` — :class:`~.settings.ExecutionSettings`.
* :mod:`.verify` — where objects are; goal checks.
* :mod:`.render` — PNG snapshots and GIF recordings (TinyRenderer).
"""

import tamp_cli._pybullet  # noqa: F401  (PyBullet without its banner, before any submodule imports it)
