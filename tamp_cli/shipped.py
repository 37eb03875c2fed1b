"""What tamp ships inside its package: example scenarios and a MotionBenchMaker sample.

Both are package data (:mod:`tamp_cli.data`) read with :mod:`importlib.resources`, so the commands that
default to them work after ``pip install`` from any folder. The repository's top-level ``scenarios/`` is a
link to the same folder, so there is one copy of each file.
"""

from __future__ import annotations

import atexit
import contextlib
import os
import shutil
import tarfile
import tempfile
from collections.abc import Iterator
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from tamp_cli.errors import InputError, OutputError, ScenarioError, UnknownNameError

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

__all__ = [
    "MBM_ENV",
    "MBM_SAMPLE_SETS",
    "copy_scenario",
    "extract_mbm_sample",
    "mbm_sample",
    "mbm_source",
    "resolve_scenario",
    "scenario_description",
    "scenario_names",
    "scenario_path",
]

#: Environment variable naming a folder of MotionBenchMaker sets that replaces the shipped sample.
MBM_ENV = "TAMP_MBM_DIR"
#: The sets in the shipped sample.
MBM_SAMPLE_SETS = ("bookshelf_small_panda", "box_panda", "table_pick_panda")
_DATA = "tamp_cli.data"
_MBM_ARCHIVE = "panda_sample.tar.xz"
_files = contextlib.ExitStack()
atexit.register(_files.close)


def _on_disk(item: Traversable) -> Path:
    """A real path for a package resource (extracted for the life of the process if the package is zipped)."""
    if isinstance(item, Path):
        return item
    return _files.enter_context(resources.as_file(item))


def _scenario_dir() -> Traversable:
    return resources.files(_DATA).joinpath("scenarios")


def scenario_names() -> list[str]:
    """The names of the shipped scenarios (file stems), sorted."""
    return sorted(p.name.removesuffix(".yaml") for p in _scenario_dir().iterdir() if p.name.endswith(".yaml"))


def scenario_path(name: str) -> Path:
    """The file of the shipped scenario ``name``.

    Raises:
        UnknownNameError: no shipped scenario has that name (the message lists them).
    """
    names = scenario_names()
    if name not in names:
        raise UnknownNameError(f"no shipped scenario {name!r}; shipped: {', '.join(names)}")
    return _on_disk(_scenario_dir().joinpath(f"{name}.yaml"))


def scenario_description(name: str) -> str:
    """The ``description`` of a shipped scenario (empty when it has none)."""
    data = yaml.safe_load(scenario_path(name).read_text(encoding="utf-8"))
    return str(data.get("description", "")) if isinstance(data, dict) else ""


def _is_bare_name(text: str) -> bool:
    return bool(text) and "/" not in text and os.sep not in text and not text.endswith((".yaml", ".yml"))


def resolve_scenario(arg: Path | str) -> Path:
    """A scenario argument as a file: an existing path as given, else a shipped scenario's name.

    Raises:
        ScenarioError: neither a file nor a shipped name (with a hint when the file name is a shipped one).
    """
    path = Path(arg)
    if os.path.exists(path):  # unlike Path.exists, False for names the OS refuses (too long, NUL)
        return path
    text = str(arg)
    names = scenario_names()
    if _is_bare_name(text):
        if text in names:
            return scenario_path(text)
        raise ScenarioError(f"{text}: no such file, and no shipped scenario of that name; shipped: {', '.join(names)}")
    if path.stem in names:
        raise ScenarioError(f"{path}: no such file (a shipped scenario has that name: give {path.stem!r} alone)")
    return path


def copy_scenario(name: str, dest: Path, *, force: bool = False) -> Path:
    """Copy the shipped scenario ``name`` to ``dest`` (a file, or a folder to put ``<name>.yaml`` in).

    Raises:
        UnknownNameError: no such shipped scenario.
        OutputError: ``dest`` exists (without ``force``) or cannot be written.
    """
    source = scenario_path(name)
    target = dest / f"{name}.yaml" if dest.is_dir() else dest
    if target.exists() and not force:
        raise OutputError(f"{target}: exists; use --force to overwrite it")
    from tamp_cli.atomic import write_text

    return write_text(target, source.read_text(encoding="utf-8"))


def mbm_source(path: Path | None = None) -> str:
    """Where the MotionBenchMaker problems of a benchmark come from, in words (for summaries and logs)."""
    if path is not None:
        return str(path)
    env = os.environ.get(MBM_ENV)
    if env:
        return f"{env} (${MBM_ENV})"
    return f"the shipped sample ({', '.join(MBM_SAMPLE_SETS)})"


@contextlib.contextmanager
def mbm_sample(path: Path | None = None) -> Iterator[Path]:
    """A folder of MotionBenchMaker sets: ``path`` if given, else ``$TAMP_MBM_DIR``, else the shipped
    sample, extracted into a temporary folder that is removed when the block ends.

    Raises:
        InputError: ``$TAMP_MBM_DIR`` names no folder.
    """
    if path is not None:
        yield path
        return
    env = os.environ.get(MBM_ENV)
    if env:
        if not Path(env).is_dir():
            raise InputError(f"${MBM_ENV}={env}: no such folder (expected a MotionBenchMaker set or a folder of sets)")
        yield Path(env)
        return
    with extract_mbm_sample() as sample:
        yield sample


@contextlib.contextmanager
def extract_mbm_sample() -> Iterator[Path]:
    """The shipped MotionBenchMaker sample, extracted into a temporary folder removed when the block ends."""
    archive = resources.files(_DATA).joinpath("motionbenchmaker", _MBM_ARCHIVE)
    tmp = Path(tempfile.mkdtemp(prefix="tamp-mbm-"))
    try:
        with archive.open("rb") as raw, tarfile.open(fileobj=raw, mode="r:xz") as tar:
            if hasattr(tarfile, "data_filter"):
                tar.extractall(tmp, filter="data")
            else:  # Python < 3.10.12 / 3.11.4: the archive is ours and holds only plain files
                tar.extractall(tmp)
        yield tmp
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
