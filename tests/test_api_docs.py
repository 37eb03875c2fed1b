"""docs/api.md's example is real code: extract its python block and run it in a fresh interpreter."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def python_blocks(markdown: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```$", markdown, flags=re.MULTILINE | re.DOTALL)


def test_api_example_runs_and_prints_what_it_shows(tmp_path: Path) -> None:
    blocks = python_blocks((REPO / "docs" / "api.md").read_text(encoding="utf-8"))
    assert len(blocks) == 1, "docs/api.md has one runnable example (other snippets are plain ``` blocks)"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run(
        [sys.executable, "-c", blocks[0]], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "True"
    assert lines[1].startswith("table_cleaning [")
    assert lines[2].startswith("success True 10 steps"), lines[2]
    assert "'report.json'" in lines[3]
    assert lines[4] == "['gen_s0_0000', 'gen_s0_0001']"
    assert lines[5] == "plugin"
    assert lines[6] == "['ompl.RRTConnect', 'my_birrt'] 6 runs"
    assert lines[7] == "True"
    assert not list(tmp_path.iterdir()), "the example writes only into its own temporary folder"
