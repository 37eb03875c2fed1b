"""The scenario format as JSON Schema (for editors: yaml-language-server, VS Code, ...)."""

from __future__ import annotations

from typing import Any

from tamp_cli.scenario.model import SCHEMA_VERSION, Scenario


def scenario_json_schema() -> dict[str, Any]:
    """JSON Schema (draft 2020-12) of the scenario format, keyed by the names used in YAML files."""
    schema = Scenario.model_json_schema(by_alias=True, mode="validation")
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = f"https://tamp.dev/schema/scenario-v{SCHEMA_VERSION}.json"
    schema["title"] = f"tamp scenario (schema {SCHEMA_VERSION})"
    return schema
