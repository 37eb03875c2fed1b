"""Progress on stderr while a command works: a bar with ETA or a spinner on a terminal, plain lines elsewhere.

On a terminal, ``tamp bench`` shows a rich progress bar (runs done, elapsed, remaining) and ``tamp plan``
a spinner naming its current stage (taken from the library's INFO log: task planning, a step's motion,
writing the outputs). When stderr is not a terminal (CI, ``nohup``, a pipe), both print one plain line
every :func:`interval_s` seconds instead, and nothing before the first interval has passed, so a short
command's stderr holds only its result or its one error line. Only the CLI imports this module.
"""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from types import TracebackType
from typing import Any

from rich.console import Console

#: Environment variable: seconds between plain progress lines when stderr is not a terminal.
INTERVAL_ENV = "TAMP_PROGRESS_INTERVAL"
#: Default seconds between plain progress lines.
DEFAULT_INTERVAL_S = 30.0


def interval_s() -> float:
    """Seconds between plain progress lines (``$TAMP_PROGRESS_INTERVAL``, default 30 s, at least 0.1 s)."""
    try:
        return max(0.1, float(os.environ.get(INTERVAL_ENV, DEFAULT_INTERVAL_S)))
    except ValueError:
        return DEFAULT_INTERVAL_S


def duration(seconds: float) -> str:
    """``75.3`` -> ``"1 min 15 s"``."""
    s = round(seconds)
    return f"{s // 60} min {s % 60} s" if s >= 60 else f"{s} s"


class Ticker:
    """A daemon thread that writes ``text()`` as one line to ``console`` every ``interval`` seconds."""

    def __init__(self, console: Console, text: Callable[[], str], interval: float) -> None:
        self.console, self.text, self.interval = console, text, interval
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="tamp-progress", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=1.0)

    def _loop(self) -> None:
        while not self._stop.wait(self.interval):
            line = self.text()
            if line and not self._stop.is_set():
                self.console.file.write(line + "\n")
                self.console.file.flush()


class BenchProgress:
    """Progress of ``tamp bench``: :meth:`on_start` and :meth:`on_record` are the runner's hooks."""

    def __init__(self, console: Console) -> None:
        self.console = console
        self.total: int | None = None
        self.done = 0
        self.current = "preparing"
        self.t0 = self.t_runs = time.perf_counter()
        self._bar: Any = None
        self._task: Any = None
        self._ticker: Ticker | None = None

    def __enter__(self) -> BenchProgress:
        if self.console.is_terminal:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=self.console,
                transient=True,
            )
            self._bar.start()
            self._task = self._bar.add_task("preparing", total=None)
        else:
            self._ticker = Ticker(self.console, self.line, interval_s())
            self._ticker.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        if self._bar is not None:
            self._bar.stop()
        if self._ticker is not None:
            self._ticker.stop()

    def on_start(self, total: int, experiments: int) -> None:
        self.total, self.t_runs = total, time.perf_counter()
        self.current = f"bench ({experiments} experiments)"
        if self._bar is not None:
            self._bar.update(self._task, total=total, description=self.current)

    def on_record(self, record: Any) -> None:
        self.advance(f"{record.problem} {record.planner}")

    def advance(self, label: str) -> None:
        """One more run finished; ``label`` says which."""
        self.done += 1
        self.current = label
        if self._bar is not None:
            self._bar.update(self._task, advance=1, description=self.current)

    def line(self) -> str:
        """The plain progress line: runs done of all, elapsed, and the remaining time at the rate so far."""
        elapsed = time.perf_counter() - self.t0
        if not self.total:
            return f"bench: {self.current}, {duration(elapsed)} elapsed"
        rate = (time.perf_counter() - self.t_runs) / self.done if self.done else 0.0
        left = f", about {duration(rate * (self.total - self.done))} left" if self.done else ""
        share = 100 * self.done / self.total
        return f"bench: {self.done}/{self.total} runs ({share:.0f}%), {duration(elapsed)} elapsed{left}"


class StageSpinner(logging.Handler):
    """Shows the latest INFO message of the ``tamp_cli`` logger as the current stage of a command.

    A spinner on a terminal (paused while the command prints its own lines, see :meth:`paused`), plain
    lines every :func:`interval_s` seconds otherwise. Disabled (``enabled=False``) it does nothing.
    """

    LOGGER = "tamp_cli"

    def __init__(self, console: Console, command: str, enabled: bool = True) -> None:
        super().__init__(logging.INFO)
        self.console, self.command, self.enabled = console, command, enabled
        self.stage = "starting"
        self.t0 = time.perf_counter()
        self._status: Any = None
        self._ticker: Ticker | None = None
        self._level = logging.NOTSET

    def __enter__(self) -> StageSpinner:
        if not self.enabled:
            return self
        logger = logging.getLogger(self.LOGGER)
        self._level = logger.level
        if logger.getEffectiveLevel() > logging.INFO:
            logger.setLevel(logging.INFO)
        logger.addHandler(self)
        if self.console.is_terminal:
            self._status = self.console.status(self._text(), spinner="dots")
            self._status.start()
        else:
            self._ticker = Ticker(self.console, self._line, interval_s())
            self._ticker.start()
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None) -> None:
        if not self.enabled:
            return
        logger = logging.getLogger(self.LOGGER)
        logger.removeHandler(self)
        logger.setLevel(self._level)
        if self._status is not None:
            self._status.stop()
        if self._ticker is not None:
            self._ticker.stop()

    def emit(self, record: logging.LogRecord) -> None:
        self.stage = record.getMessage().splitlines()[0][:100] if record.getMessage() else self.stage
        if self._status is not None:
            self._status.update(self._text())

    def pause(self) -> None:
        """Hide the spinner (before the command prints a line of its own)."""
        if self._status is not None:
            self._status.stop()

    def resume(self) -> None:
        """Show the spinner again."""
        if self._status is not None:
            self._status.start()

    def _text(self) -> str:
        return f"{self.command}: {self.stage}"

    def _line(self) -> str:
        return f"{self.command}: {self.stage} ({duration(time.perf_counter() - self.t0)} elapsed)"
