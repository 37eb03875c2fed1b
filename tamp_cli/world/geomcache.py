"""A disk cache for geometry that is a pure function of its inputs: the covering balls of a hull, the capsule
fitted to a link's points, the inner volumes of a mesh file.

These are computed once per process from the same meshes in every run (about 0.5 s of CPU for the Panda:
the covers of the bound model, the re-check's capsules, the inscribed volumes), and their inputs never
change between runs. :func:`cached` keeps each result in a file named by a digest of

* what is computed (``kind``) and its inputs, as bytes (the points themselves, or a mesh file's content);
* the source of every module of ``tamp_cli/world`` and the Python, numpy and scipy versions (a changed
  computation never reads an old entry).

A result read back is the one computed (pickle keeps float64 bit for bit). The folder is
``$TAMP_CACHE_DIR``, else ``$XDG_CACHE_HOME/tamp``, else ``~/.cache/tamp``; ``TAMP_CACHE_DIR=off``
turns the cache off. An unreadable or unwritable entry is computed again, never an error. The entries are
pickles written by this user's own runs, trusted as numba's compiled-kernel cache is.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import pickle
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

log = logging.getLogger(__name__)

T = TypeVar("T")

#: Bumped when the entry format changes.
_FORMAT = b"1"


@functools.lru_cache(maxsize=1)
def code_version() -> bytes:
    """A digest of every module's source in ``tamp_cli/world`` (and its subpackages), and of the Python,
    numpy and scipy versions that ran them."""
    import numpy
    import scipy

    digest = hashlib.sha256(_FORMAT + f"{sys.version}|{numpy.__version__}|{scipy.__version__}".encode())
    root = Path(__file__).parent
    for path in sorted(root.rglob("*.py")):
        digest.update(str(path.relative_to(root)).encode())
        digest.update(path.read_bytes())
    return digest.digest()


def cache_dir() -> Path | None:
    """Where entries live, or None when the cache is off."""
    configured = os.environ.get("TAMP_CACHE_DIR")
    if configured is not None:
        return None if configured.strip().lower() in ("", "off", "0", "none") else Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "tamp"


def digest_of_file(path: str) -> bytes:
    """A digest of the content of the file at ``path`` (read every time: a file rewritten within the
    file system's timestamp resolution, at the same size, must not keep its old digest)."""
    return hashlib.sha256(Path(path).read_bytes()).digest()


def cached(kind: str, key: bytes, compute: Callable[[], T]) -> T:
    """``compute()``, or the result an earlier run stored for the same ``kind``, ``key`` and code."""
    folder = cache_dir()
    if folder is None:
        return compute()
    name = hashlib.sha256(kind.encode() + b"\0" + code_version() + b"\0" + key).hexdigest()
    path = folder / f"{kind}-{name[:40]}.pkl"
    try:
        with path.open("rb") as fh:
            value: T = pickle.load(fh)
        return value
    except FileNotFoundError:
        pass
    except Exception as exc:  # a torn or foreign file: compute it again
        log.debug("geometry cache: cannot read %s (%s)", path, exc)
    value = compute()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=folder)
        try:
            with os.fdopen(fd, "wb") as fh:
                pickle.dump(value, fh, protocol=pickle.HIGHEST_PROTOCOL)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError as exc:
        log.debug("geometry cache: cannot write %s (%s)", path, exc)
    return value
