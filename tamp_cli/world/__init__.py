"""The PyBullet side of tamp: the world, its collision checker, the path re-check and IK.

* :mod:`.world` — :class:`~.world.World`, one private DIRECT client with the Panda and the scene;
* :mod:`.scene` — scenario -> :class:`~tamp_cli.geometry.WorldSpec`;
* :mod:`.collision` — :class:`~.collision.CollisionChecker`, the planners' fast state/edge checks;
* :mod:`.boundcheck` — :class:`~.boundcheck.BoundChecker`, the same verdicts, bound-first (outer bounds
  in :mod:`.covers`, :mod:`.boundmodel`, :mod:`.statekernels`, :mod:`.pairkernels`; collision proofs in
  :mod:`.inscribed`, :mod:`.proofkernels`);
* :mod:`.recheck` — :func:`~.recheck.validate_path`, the independent stateless re-check (fenced off:
  see ``docs/safety.md``);
* :mod:`.bounds`, :mod:`.kinematics`, :mod:`.pairtable` — proven bounding volumes, vectorised link
  frames and pair distance tables, shared by the re-check's prefilter and the planners' checker;
* :mod:`.ik` — :func:`~.ik.solve_ik` and :func:`~.ik.forward_kinematics`;
* :mod:`.robot`, :mod:`.selfpairs`, :mod:`.filters`, :mod:`.bodies`, :mod:`.pb` — their parts.

Import the submodules directly; this package imports nothing so that ``tamp --help`` stays fast.
"""

import tamp_cli._pybullet  # noqa: F401  (PyBullet without its banner, before any submodule imports it)
