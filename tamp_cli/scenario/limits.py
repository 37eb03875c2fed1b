"""Every limit and physical range of the scenario format, in one place.

docs/scenario-format.md lists them (a test checks that it does). A file outside a limit is refused at
load with exit code 2 and a message that names the limit. The ranges are generous for table-cleaning
scenes (a Panda reaches 0.855 m) while keeping out values no planner or simulator can work with.
"""

from __future__ import annotations

# --- the file and its YAML -------------------------------------------------------------------------
#: Largest scenario file [bytes].
MAX_FILE_BYTES = 1_000_000
#: Deepest nesting of YAML lists and mappings (the format itself needs 5).
MAX_DEPTH = 20
#: Most YAML nodes of the document once aliases are expanded (an alias counts its whole target).
MAX_NODES = 200_000
#: Longest number, in characters (a longer run of digits is no physical quantity).
MAX_NUMBER_CHARS = 40
#: Longest name, in characters (names become PDDL symbols and run-folder names).
MAX_NAME_CHARS = 64
#: Longest free text (``description``, ``expect.message_contains``, planner names and settings).
MAX_TEXT_CHARS = 10_000
#: Largest URDF file [bytes].
MAX_URDF_BYTES = 20_000_000

# --- counts ------------------------------------------------------------------------------------------
#: Most objects in one scenario.
MAX_OBJECTS = 1000
#: Most bins in one scenario.
MAX_BINS = 100
#: Most injected faults.
MAX_FAULTS = 100
#: Most planner settings under ``planning.params``.
MAX_PARAMS = 50

# --- physical ranges ---------------------------------------------------------------------------------
#: Every coordinate of a position lies within ±this [m].
MAX_COORDINATE_M = 50.0
#: Every body lies within this horizontal distance of the robot's base [m].
MAX_DISTANCE_FROM_BASE_M = 10.0
#: Shortest length of any size, radius or wall [m].
MIN_LENGTH_M = 0.001
#: Longest extent of an object, bin or the sponge [m].
MAX_BODY_SIZE_M = 5.0
#: Longest extent of the table's top [m].
MAX_TABLE_SIZE_M = 20.0
#: Highest table top above the floor [m].
MAX_TABLE_HEIGHT_M = 5.0
#: Lightest and heaviest mass of an object or the sponge [kg] (the Panda's payload is 3 kg).
MIN_MASS_KG = 0.001
MAX_MASS_KG = 3.0
#: Range of a URDF's ``scale``.
MIN_URDF_SCALE = 0.01
MAX_URDF_SCALE = 10.0
#: Longest time limit per motion query [s].
MAX_TIME_LIMIT_S = 3600.0
#: Default planning clearance [m]: inside a motion query every unallowed pair keeps this distance
#: (docs/safety.md, "The planning clearance").
DEFAULT_CLEARANCE_M = 2e-3
#: Largest planning clearance [m] (``planning.clearance_m``, ``--clearance``).
MAX_CLEARANCE_M = 0.05
#: Largest seed: OMPL and NumPy take unsigned 32-bit seeds.
MAX_SEED = 2**32 - 1
#: Largest displacement of a ``release_offset`` fault, per axis [m].
MAX_FAULT_OFFSET_M = 1.0
#: Largest ``expect.plan_length`` and ``expect.replans``.
MAX_EXPECTED_COUNT = 100_000


def check_seed(seed: object, source: str = "--seed") -> int:
    """``seed`` when it is an integer within 0..:data:`MAX_SEED`, else :class:`~tamp_cli.errors.InputError`."""
    from tamp_cli.errors import InputError

    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise InputError(f"{source} {str(seed)[:40]}: expected an integer from 0 to {MAX_SEED} (32 bits)")
    return seed


def check_time_limit(seconds: object, source: str = "--time-limit") -> float:
    """``seconds`` when it is a finite number within (0, :data:`MAX_TIME_LIMIT_S`], else an InputError."""
    import math

    from tamp_cli.errors import InputError

    ok = isinstance(seconds, int | float) and not isinstance(seconds, bool) and math.isfinite(seconds)
    if not ok or not 0 < float(seconds) <= MAX_TIME_LIMIT_S:  # type: ignore[arg-type]
        raise InputError(
            f"{source} {str(seconds)[:40]}: expected seconds, more than 0 and at most {MAX_TIME_LIMIT_S:g}"
        )
    return float(seconds)  # type: ignore[arg-type]
