"""The verdict on every path before it may be executed: the sampled re-check, then the edge certificate.

:class:`PathVerifier` runs :func:`~.validate.validate_path` and, if it passes, :func:`~.certify.certify_path`
on the planning world, and remembers every passing verdict by the path's content, so that the run can
refuse to execute a path that was never verified and report, per segment, how its edges were shown free.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from tamp_cli.world.acm import Allowance, Scope
from tamp_cli.world.recheck import kernels
from tamp_cli.world.recheck.certify import PathCertificate, certify_path
from tamp_cli.world.recheck.validate import VALIDATE_RESOLUTION_RAD, PathCheck, validate_path_with_bounds
from tamp_cli.world.weak import HoldsWorld
from tamp_cli.world.world import World

FloatArray = npt.NDArray[np.float64]


def path_key(path: FloatArray) -> str:
    """A digest of a path's waypoints (float64, bit for bit)."""
    return hashlib.sha1(np.ascontiguousarray(path, dtype=np.float64).tobytes()).hexdigest()


@dataclass(frozen=True)
class Verdict:
    """What the independent checks said about one path.

    Attributes:
        ok: the re-check passed and every edge is certified or densely checked.
        reason: why not, empty when ``ok``.
        check: the sampled re-check's verdict.
        certificate: the edge certificate (None when the re-check already failed).
        allowances: the ACM entries in force during the check, the grasp of a held object excepted.
    """

    ok: bool
    reason: str
    check: PathCheck
    certificate: PathCertificate | None
    allowances: tuple[Allowance, ...]

    def as_dict(self) -> dict[str, Any]:
        """For report.json: how the path's edges were shown free."""
        cert = self.certificate
        edges = cert.edges if cert is not None else []
        return {
            "edges": len(edges),
            "certified_edges": sum(e.certified for e in edges),
            "dense_edges": sum(not e.certified for e in edges),
            "recheck_states": self.check.n_states,
            "added_samples": sum(e.added_samples for e in edges),
        }


class PathVerifier(HoldsWorld):
    """Verifies paths in one (planning) world and remembers the passing verdicts.

    Args:
        world: the planning world; its ACM and held object at call time are what a path is checked with.
        resolution: the re-check's state spacing [rad, L2].
    """

    def __init__(self, world: World, resolution: float = VALIDATE_RESOLUTION_RAD) -> None:
        self._hold(world)
        self.resolution = resolution
        self._passed: dict[str, Verdict] = {}
        kernels.warm()  # the prefilter's compiled bounds, loaded before the first path is timed

    def check(self, path: FloatArray) -> Verdict:
        """Re-check and certify ``path`` (N, 7) [rad]; the world's arm is left where it was."""
        world = self.world
        q = world.joints()
        entries = tuple(e for e in world.acm.entries if e.scope is not Scope.GRASP)
        certificate: PathCertificate | None = None
        try:
            check, samples = validate_path_with_bounds(world, path, resolution=self.resolution)
            if check.ok:  # the certificate starts from the re-check's samples and their bounds
                certificate = certify_path(world, path, resolution=self.resolution, samples=samples)
        finally:
            world.set_joints(q)
        if not check.ok:
            return Verdict(False, check.reason, check, None, entries)
        assert certificate is not None
        if not certificate.ok:
            return Verdict(False, certificate.summary(), check, certificate, entries)
        verdict = Verdict(True, "", check, certificate, entries)
        self._passed[path_key(path)] = verdict
        return verdict

    def verdict_of(self, path: FloatArray) -> Verdict | None:
        """The passing verdict of a path with exactly these waypoints, or None if it never passed."""
        return self._passed.get(path_key(path))
