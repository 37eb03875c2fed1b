"""Scenario files: the typed format (:mod:`.model`), loading with located errors (:mod:`.load`) and the
semantic checks (:mod:`.checks`)."""

from tamp_cli.scenario.load import load_scenario
from tamp_cli.scenario.model import SCHEMA_VERSION, Scenario

__all__ = ["SCHEMA_VERSION", "Scenario", "load_scenario"]
