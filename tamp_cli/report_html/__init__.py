"""report.html: a self-contained page of a run (``tamp plan``) or a benchmark (``tamp bench``, each suite).

The pages are Jinja2 templates (``templates/``) rendered with autoescaping on, so every value from a
scenario or a report is HTML-escaped. Pictures are embedded as base64 ``data:`` URIs, so the page can be
mailed or archived alone; the animation of ``--record`` is linked, not embedded (it can be large).
Every page is written atomically (:mod:`tamp_cli.atomic`).
"""

from __future__ import annotations

from tamp_cli.report_html.bench import write_bench_html
from tamp_cli.report_html.plan import write_plan_html
from tamp_cli.report_html.scenes import write_scenes_html

__all__ = ["write_bench_html", "write_plan_html", "write_scenes_html"]
