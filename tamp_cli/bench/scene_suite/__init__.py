"""``tamp bench --suite scenes``: success over random (or given) table-cleaning scenes.

Each scene runs ``tamp plan`` end to end (task plan, motion, physics, verified goals); the paper's scene
runs among them as the time reference. See docs/scenes.md.
"""

from tamp_cli.bench.scene_suite.api import SceneBenchResult, run_scene_bench, scene_jobs
from tamp_cli.bench.scene_suite.spec import SceneBenchConfig, SceneJob, SceneRecord

__all__ = ["SceneBenchConfig", "SceneBenchResult", "SceneJob", "SceneRecord", "run_scene_bench", "scene_jobs"]
