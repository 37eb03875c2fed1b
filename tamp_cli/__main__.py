"""Allow ``python -m tamp_cli``."""

from tamp_cli.entry import run

run()
