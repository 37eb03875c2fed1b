"""The Jinja2 environment of the report pages and the helpers their templates use."""

from __future__ import annotations

import base64
import mimetypes
from functools import cache
from pathlib import Path
from typing import Any

from tamp_cli.atomic import write_text
from tamp_cli.errors import OutputError

__all__ = ["data_uri", "environment", "write_page"]


@cache
def environment() -> Any:
    """The Jinja2 environment: templates from this package, autoescaping on, undefined names are errors."""
    import jinja2

    env = jinja2.Environment(
        loader=jinja2.PackageLoader("tamp_cli.report_html", "templates"),
        autoescape=jinja2.select_autoescape(enabled_extensions=("html", "j2"), default=True),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["num"] = _num
    return env


def _num(value: Any, spec: str = ".3f", scale: float = 1.0) -> str:
    """``value * scale`` formatted with ``spec``; ``-`` for None."""
    if value is None:
        return "-"
    return format(float(value) * scale, spec)


def data_uri(path: Path) -> str:
    """The file at ``path`` as a base64 ``data:`` URI (its MIME type from its suffix).

    Raises:
        OutputError: the file cannot be read.
    """
    mime = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
    try:
        payload = base64.b64encode(path.read_bytes()).decode("ascii")
    except OSError as exc:
        raise OutputError(f"{path}: cannot read it for report.html ({exc.strerror or exc})") from exc
    return f"data:{mime};base64,{payload}"


def write_page(path: Path, template: str, **context: Any) -> Path:
    """Render ``template`` with ``context`` and write it at ``path``, atomically."""
    return write_text(path, environment().get_template(template).render(**context))
