"""tamp: task-and-motion planning for a Franka Panda arm.

The CLI lives in :mod:`tamp_cli.main`; everything else is a library that returns values or raises
:class:`tamp_cli.errors.TampError` subclasses.
"""

__version__ = "0.1.0"
