"""Where an object's URDF file comes from: inside pybullet_data, or next to the scenario file.

A ``path`` is relative, has no ``..`` part and ends in ``.urdf``. It is looked up in pybullet_data first
(where the shipped scenarios' trays and mugs are), then in the scenario file's folder. The file found
must be a readable regular file of at most :data:`~tamp_cli.scenario.limits.MAX_URDF_BYTES` whose XML
root element is ``<robot>``. Otherwise the loader refuses the path and says where it looked.
"""

from __future__ import annotations

import os
import stat
import xml.etree.ElementTree as ElementTree
from pathlib import Path, PurePosixPath

from tamp_cli.errors import clip, echo, escape
from tamp_cli.scenario import limits


def pybullet_data_dir() -> Path:
    """pybullet_data's folder (``pybullet_data`` is a plain package of data files)."""
    import pybullet_data

    return Path(pybullet_data.getDataPath())


def resolve_urdf(path: str, scenario_dir: Path | None) -> str:
    """The path PyBullet should load: ``path`` itself when it is in pybullet_data, else an absolute path.

    Raises:
        ValueError: the path is malformed or names no readable URDF in either place (the message says why).
    """
    shown = echo(path)
    if not path.strip():
        raise ValueError("the URDF path is empty; give a path such as tray/traybox.urdf")
    pure = PurePosixPath(path)
    if pure.is_absolute() or path.startswith("~") or "\\" in path:
        raise ValueError(f"URDF path {shown} must be relative, to pybullet_data or to the scenario file's folder")
    if ".." in pure.parts:
        raise ValueError(f"URDF path {shown} may not climb out of its folder with '..'")
    if pure.suffix.lower() != ".urdf":
        raise ValueError(f"URDF path {shown} does not end in .urdf")
    places: list[tuple[str, Path]] = [("pybullet_data", pybullet_data_dir())]
    if scenario_dir is not None:
        places.append(("the scenario file's folder", scenario_dir))
    for _, folder in places:
        candidate = folder / path
        problem = _urdf_problem(candidate)
        if problem == "missing":
            continue
        if problem:
            raise ValueError(f"URDF path {shown}: {clip(escape(str(candidate)), 200)} {problem}")
        return path if folder == places[0][1] else str(candidate.absolute())
    where = " nor ".join(f"in {name} ({clip(escape(str(folder)), 120)})" for name, folder in places)
    raise ValueError(f"URDF path {shown} names no file {where}")


def _urdf_problem(candidate: Path) -> str | None:
    """None for a usable URDF, ``"missing"`` when there is no file, else what is wrong with it."""
    try:
        info = os.stat(candidate)
    except FileNotFoundError:
        return "missing"
    except (OSError, ValueError) as exc:
        return f"cannot be read ({escape(getattr(exc, 'strerror', None) or str(exc))})"
    if stat.S_ISDIR(info.st_mode):
        return "is a folder, not a URDF file"
    if not stat.S_ISREG(info.st_mode):
        return "is not a regular file"
    if info.st_size > limits.MAX_URDF_BYTES:
        return f"has {info.st_size} bytes; URDF files have at most {limits.MAX_URDF_BYTES}"
    if not os.access(candidate, os.R_OK):
        return "is not readable"
    try:
        with open(candidate, "rb") as handle:
            for _event, element in ElementTree.iterparse(handle, events=("start",)):
                if element.tag == "robot":
                    return None
                return f"is XML whose root is <{escape(element.tag)[:40]}>, not <robot>"
    except (ElementTree.ParseError, OSError, ValueError) as exc:
        return f"is not URDF (XML) ({escape(str(exc))[:120]})"
    return "is empty"
