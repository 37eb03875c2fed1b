"""A full run: task plan -> per-action motion -> physics execution -> monitoring/replanning -> verification."""
