"""The README's and docs/outputs.md's example of `tamp plan` come from a real run and cannot go stale.

Each example block (a ``console`` block with the task plan, the steps and the goals) is compared line by
line with a real ``tamp plan scenarios/table_cleaning.yaml`` of this code: every line the block shows must
be the run's line with the same beginning, equal apart from wall-clock times (``0.01 s``) and the output
folder. A number that changes for any other reason (a path length, the collision checks, the coverage)
makes the test fail. ``TAMP_UPDATE_DOCS=1 pytest tests/run/test_doc_examples.py`` rewrites the blocks
from the run (lines the block leaves out, ``...``, stay left out).
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from tests.conftest import PAPER_SCENARIO, REPO
from tests.run.conftest import PlanRunner

DOCS = [REPO / "README.md", REPO / "docs" / "outputs.md"]
BLOCK = re.compile(r"```console\n(.*?)```", re.S)
WALL_TIME = re.compile(r"\b\d+\.\d+ s\b")
#: Characters of a line that identify it: the step number and action, the goal, the line's kind.
KEY_CHARS = 36


def _examples(text: str) -> list[tuple[int, int]]:
    """Spans of the example blocks of a full `tamp plan` run of the paper scene."""
    return [m.span(1) for m in BLOCK.finditer(text) if "task plan: " in m.group(1) and "goal clean(" in m.group(1)]


def _checked(line: str) -> bool:
    return bool(line.strip()) and line.strip() != "..." and not line.startswith(("$ ", "outputs: "))


def _mask(line: str) -> str:
    return WALL_TIME.sub("<wall> s", line)


@pytest.fixture(scope="module")
def run_lines(plan_run: PlanRunner) -> dict[str, str]:
    run = plan_run(PAPER_SCENARIO)
    assert run.result.exit_code == 0, run.result.stderr
    lines = run.result.stdout.splitlines()
    keys = [ln[:KEY_CHARS] for ln in lines]
    assert len(set(keys)) == len(keys), "two lines of the run share a key"
    assert lines[-1].startswith("outputs: ")
    return dict(zip(keys, lines, strict=True))


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.name)
def test_the_example_output_is_what_tamp_plan_prints(doc: Path, run_lines: dict[str, str]) -> None:
    text = doc.read_text(encoding="utf-8")
    spans = _examples(text)
    assert spans, f"{doc.name}: no example of tamp plan's output"
    update = os.environ.get("TAMP_UPDATE_DOCS") == "1"
    for start, end in reversed(spans):
        block = text[start:end].splitlines()
        new = []
        for line in block:
            if not _checked(line):
                new.append(line)
                continue
            actual = run_lines.get(line[:KEY_CHARS])
            assert actual is not None, f"{doc.name}: the run prints no line like {line!r}"
            if not update:
                assert _mask(line) == _mask(actual), f"{doc.name}: stale example line\n  doc: {line}\n  run: {actual}"
            new.append(actual)
        text = text[:start] + "\n".join(new) + "\n" + text[end:]
    if update:
        doc.write_text(text, encoding="utf-8")
