"""Allow ``python -m tamp_cli``."""

from tamp_cli.main import run

run()
