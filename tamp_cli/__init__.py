"""tamp: task-and-motion planning for a Franka Panda arm.

The CLI lives in :mod:`tamp_cli.main`; everything else is a library that returns values or raises
:class:`tamp_cli.errors.TampError` subclasses.
"""

__version__ = "0.1.0"

import logging as _logging

# Libraries log, the CLI decides what is shown: without this, warnings would reach stderr unasked.
_logging.getLogger(__name__).addHandler(_logging.NullHandler())
