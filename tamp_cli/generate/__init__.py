"""Random table-cleaning scenarios for ``tamp generate`` and ``tamp bench --suite scenes``.

>>> from tamp_cli.generate import generate_scenes, write_scenes
>>> paths = write_scenes(generate_scenes(seed=0, count=3, objects=(1, 4)), out_dir)  # doctest: +SKIP
"""

import tamp_cli._pybullet  # noqa: F401  (PyBullet without its banner, before any submodule imports it)
from tamp_cli.generate.generator import (
    DEFAULT_OBJECTS,
    GeneratedScene,
    generate_scene,
    generate_scenes,
    parse_object_range,
)
from tamp_cli.generate.writer import scene_yaml, write_scenes

__all__ = [
    "DEFAULT_OBJECTS",
    "GeneratedScene",
    "generate_scene",
    "generate_scenes",
    "parse_object_range",
    "scene_yaml",
    "write_scenes",
]
