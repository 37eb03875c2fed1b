"""The geometry disk cache: a stored result comes back bit for bit, and a changed input, mesh file or code
computes it again."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tamp_cli.world import geomcache
from tamp_cli.world.bounds import fit_capsule, obj_vertices
from tamp_cli.world.inscribed import _mesh_inner


@pytest.fixture()
def folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("TAMP_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache"


def test_a_stored_result_comes_back_until_its_key_or_the_code_changes(
    folder: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    calls: list[int] = []

    def compute() -> np.ndarray:
        calls.append(1)
        return np.random.default_rng(len(calls)).normal(size=5)

    first = geomcache.cached("test", b"a", compute)
    again = geomcache.cached("test", b"a", compute)
    assert len(calls) == 1 and again.tobytes() == first.tobytes()
    geomcache.cached("test", b"b", compute)  # another key
    assert len(calls) == 2
    monkeypatch.setattr(geomcache, "code_version", lambda: b"other code")
    changed = geomcache.cached("test", b"a", compute)  # the same key, other code
    assert len(calls) == 3 and changed.tobytes() != first.tobytes()


def test_a_torn_entry_is_computed_again_and_off_means_off(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    geomcache.cached("test", b"torn", lambda: 1)
    (entry,) = folder.glob("test-*.pkl")
    entry.write_bytes(b"\x80\x05 not a pickle")
    assert geomcache.cached("test", b"torn", lambda: 2) == 2
    assert geomcache.cached("test", b"torn", lambda: 3) == 2  # rewritten
    monkeypatch.setenv("TAMP_CACHE_DIR", "off")
    assert geomcache.cached("test", b"torn", lambda: 4) == 4


def test_capsules_are_the_ones_computed(folder: Path) -> None:
    rng = np.random.default_rng(3)
    points, extras = rng.normal(size=(60, 3)), np.full(60, 1e-3)
    computed = fit_capsule(points, extras)  # stored
    read = fit_capsule(points, extras)  # read back
    assert len(list(folder.glob("capsule-*.pkl"))) == 1
    assert read.a.tobytes() == computed.a.tobytes() and read.radius == computed.radius


_TETRA = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 {z}\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"


def test_a_changed_mesh_file_is_read_again(folder: Path, tmp_path: Path) -> None:
    mesh = tmp_path / "tetra.obj"
    mesh.write_text(_TETRA.format(z=0.1))
    small = _mesh_inner.__wrapped__(str(mesh), (1.0, 1.0, 1.0))
    mesh.write_text(_TETRA.format(z=0.3))  # the same path and size, maybe the same timestamp
    obj_vertices.cache_clear()  # this process's memo of the file (a new run has none)
    tall = _mesh_inner.__wrapped__(str(mesh), (1.0, 1.0, 1.0))
    assert len(small.polytopes) == len(tall.polytopes) == 1
    assert tall.polytopes[0][0][:, 2].max() == pytest.approx(0.3)  # not the stored 0.1 mesh
    assert len(list(folder.glob("mesh_inner-*.pkl"))) == 2


def test_hull_vertices_are_memoised_by_the_points_themselves() -> None:
    """The same points give the same vertices (from the memo, a copy each time); other points their own."""
    from tamp_cli.world.covers import _hull_vertices, hull_vertices

    rng = np.random.default_rng(8)
    points = rng.normal(size=(200, 3))
    before = _hull_vertices.cache_info().hits
    first, again = hull_vertices(points), hull_vertices(points.copy())
    assert _hull_vertices.cache_info().hits == before + 1 and again is not first
    np.testing.assert_array_equal(first, again)
    moved = points.copy()
    moved[0] *= 10.0  # now a vertex for sure
    assert any(np.array_equal(v, moved[0]) for v in hull_vertices(moved))
    assert not any(np.array_equal(v, moved[0]) for v in first)
