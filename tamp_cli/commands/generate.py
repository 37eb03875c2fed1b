"""``tamp generate``: write random table-cleaning scenarios, seeded and valid by construction."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from tamp_cli.console import cli_errors, print_json, stdout


def generate_command(
    out: Annotated[Path, typer.Option("--out", "-o", help="Folder the scenario files are written to.")],
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed: the same seed gives the same scenes.")] = 0,
    count: Annotated[int, typer.Option("--count", min=1, help="Number of scenes.")] = 10,
    objects: Annotated[str, typer.Option("--objects", help="Objects per scene: N or MIN-MAX (1..8).")] = "1-8",
    as_json: Annotated[bool, typer.Option("--json", help="Print the written files as JSON.")] = False,
) -> None:
    """Write COUNT random scenes: 1-8 boxes, cylinders, trays and mugs, 1-3 bins, any robot pose, faults."""
    with cli_errors():
        from tamp_cli.generate import generate_scenes, parse_object_range, write_scenes

        scenes = generate_scenes(seed, count, parse_object_range(objects))
        paths = write_scenes(scenes, out)
        if as_json:
            print_json({"seed": seed, "files": [str(p) for p in paths], "notes": [list(s.notes) for s in scenes]})
            return
        console = stdout()
        for scene, path in zip(scenes, paths, strict=True):
            n = len(scene.data["objects"])
            extra = f" ({'; '.join(scene.notes)})" if scene.notes else ""
            console.print(f"{path}: {n} object{'s' if n != 1 else ''}, {len(scene.data['bins'])} bin(s){extra}")
