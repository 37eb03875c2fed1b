"""The re-check prefilter's compiled bounds against brute force, on synthetic capsules and boxes."""

from __future__ import annotations

import numpy as np

from tamp_cli.world.bounds import rotation
from tamp_cli.world.collision import CollisionChecker
from tamp_cli.world.recheck import kernels
from tamp_cli.world.world import World


def _box_distance(points: np.ndarray, centre: np.ndarray, rot: np.ndarray, half: np.ndarray) -> np.ndarray:
    local = (points - centre) @ rot  # R^T (p - c), row by row
    return np.linalg.norm(np.maximum(np.abs(local) - half, 0.0), axis=-1)


def _point_segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact distance [m] of each of ``points`` (m, 3) from the segment ``a``-``b``: at most the distance
    to any sample of the segment, so a bound below it is below every sampled distance too."""
    d = b - a
    length2 = float(d @ d)
    t = np.zeros(len(points)) if length2 == 0.0 else np.clip((points - a) @ d / length2, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * d), axis=1)


def test_capsule_bounds_are_below_the_true_distances() -> None:
    """Capsule-vs-box and capsule-vs-capsule bounds (refined all the way: margin 1 m) never exceed the
    distance measured from 2001 points of the first segment (to the boxes, and exactly to the second
    segment), and for boxes come within the sampling allowance (half the spacing of the kernel's 8 points)
    of it."""
    rng = np.random.default_rng(12)
    n, caps, boxes = 200, 2, 3
    rot = np.tile(np.eye(3), (n, 2, 1, 1))  # frame 1 carries both capsules, at the identity
    org = np.zeros((n, 2, 3))
    cap_a = rng.uniform(-0.3, 0.3, (n, caps, 3))
    cap_b = cap_a + rng.normal(0.0, 0.15, (n, caps, 3))
    radius = rng.uniform(0.0, 0.05, caps)
    centre = rng.uniform(-0.3, 0.3, (boxes, 3))
    box_rot = np.array([rotation(q / np.linalg.norm(q)) for q in rng.normal(size=(boxes, 4))])
    half = rng.uniform(0.01, 0.1, (boxes, 3))
    reach_lo, reach_hi = centre - 0.5, centre + 0.5  # AABBs that do not exclude anything
    samples = np.linspace(0.0, 1.0, 2001)[:, None]
    for s in range(n):
        a, b = cap_a[s], cap_b[s]
        half_length = np.linalg.norm(b - a, axis=1) / 2
        out = np.zeros((1, boxes + 1))
        kernels.lower_bounds(
            rot[s : s + 1],
            org[s : s + 1],
            np.array([1, 1]),
            a,
            b,
            radius,
            half_length,
            np.array([boxes]),  # the pair test's column
            np.array([0]),
            np.array([1]),
            np.array([radius.sum()]),
            np.array([radius.sum() + half_length.sum()]),
            np.array([-np.inf]),
            np.arange(boxes),  # capsule 0 against each box (one obstacle per box)
            np.zeros(boxes, dtype=np.int64),
            np.arange(boxes),
            radius[0] + half_length[:1].repeat(boxes),
            reach_lo,
            reach_hi,
            np.arange(boxes),
            np.ones(boxes, dtype=np.int64),
            centre,
            box_rot,
            half,
            -1,  # nothing held
            np.zeros((0, 3)),
            np.zeros((0, 3, 3)),
            np.zeros((0, 3)),
            8,
            1.0,
            out,
        )
        points = a[0] + samples * (b[0] - a[0])
        for k in range(boxes):
            true = _box_distance(points, centre[k], box_rot[k], half[k]).min() - radius[0]
            assert out[0, k] <= true + 1e-12, (s, k, out[0, k], true)
            assert out[0, k] >= true - half_length[0] / 7 - half_length[0] / 1000 - 1e-9, (s, k, out[0, k], true)
        pair = _point_segment_distance(points, a[1], b[1]).min() - radius.sum()
        assert out[0, boxes] <= pair + 1e-12, (s, out[0, boxes], pair)


def _grid(centre: np.ndarray, rot: np.ndarray, half: np.ndarray, k: int = 7) -> np.ndarray:
    """k**3 points filling a box (its corners included), in the world."""
    t = np.linspace(-1.0, 1.0, k)
    local = np.stack(np.meshgrid(t, t, t), axis=-1).reshape(-1, 3) * half
    return local @ rot.T + centre


def test_box_box_bound_is_below_the_distance() -> None:
    """The separating-axis bound of two oriented boxes never exceeds the distance between points filling
    them, and is close to it for boxes far apart along a face normal."""
    rng = np.random.default_rng(13)
    close = 0
    for _ in range(300):
        ca, cb = rng.uniform(-0.3, 0.3, (2, 3))
        ra, rb = (rotation(q / np.linalg.norm(q)) for q in rng.normal(size=(2, 4)))
        ha, hb = rng.uniform(0.01, 0.15, (2, 3))
        bound = kernels.box_box(ca, ra, ha, cb, rb, hb)
        pa, pb = _grid(ca, ra, ha), _grid(cb, rb, hb)
        sampled = np.sqrt(((pa[:, None] - pb[None]) ** 2).sum(-1)).min()
        assert bound <= sampled + 1e-12, (bound, sampled)
        close += sampled > 0 and bound > 0.5 * sampled
    assert close > 50  # not a trivial bound
    # Axis-aligned, 0.2 m apart along x: exactly 0.2.
    eye, h = np.eye(3), np.full(3, 0.05)
    assert abs(kernels.box_box(np.zeros(3), eye, h, np.array([0.3, 0.0, 0.0]), eye, h) - 0.2) < 1e-12


def test_warm_loads_the_signatures_of_the_real_calls(world: World, checker: CollisionChecker) -> None:
    """After :func:`kernels.warm`, re-checking and certifying a path with a tray held compiles nothing new."""
    from tamp_cli.world.recheck.certify import certify_path
    from tamp_cli.world.recheck.validate import validate_path_with_bounds

    from .conftest import tray_grasp

    kernels.warm()
    before = (len(kernels.frames.signatures), len(kernels.lower_bounds.signatures))
    q = tray_grasp(world, checker)
    world.attach("tray1", at_q=q)
    path = np.stack([q, q + 0.05])
    _, samples = validate_path_with_bounds(world, path)
    certify_path(world, path, samples=samples)
    assert (len(kernels.frames.signatures), len(kernels.lower_bounds.signatures)) == before
