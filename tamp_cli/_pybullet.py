"""Import PyBullet without its start-up banner.

PyBullet's C extension prints ``pybullet build time: ...`` when it is first imported. The CLI promises
that stderr carries only its own one-line messages, so every package that uses PyBullet imports this
module first; it imports PyBullet once with the process's stdout and stderr pointed at /dev/null.
"""

from __future__ import annotations

import os
import sys


def _import_quietly() -> None:
    if "pybullet" in sys.modules:
        return
    try:
        saved = [os.dup(1), os.dup(2)]
    except OSError:  # no usable file descriptors (embedded interpreters): accept the banner
        import pybullet

        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        import pybullet  # noqa: F401
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


_import_quietly()
