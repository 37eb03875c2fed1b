"""Which planner configurations a benchmark runs: names from the registry, ``all``, ablation variants, the
always-present OMPL RRTConnect reference, and ``--param planner:name=value`` settings."""

from __future__ import annotations

import dataclasses

from tamp_cli.bench.spec import REFERENCE_PLANNER, PlannerSpec
from tamp_cli.errors import InputError, UnknownNameError

__all__ = ["DEFAULT_PLANNERS", "ablation_flags", "parse_params", "resolve_planners"]

#: The planners a bare ``tamp bench`` compares (the source paper's four).
DEFAULT_PLANNERS: tuple[str, ...] = ("birrt", "rrtstar", "birrtstar", "psbirrt")
_MECHANISM_DOC = "mechanism:"


def parse_params(items: tuple[str, ...] | list[str], known: list[str]) -> dict[str, dict[str, str]]:
    """Parse ``planner:name=value`` strings into ``{planner: {name: value}}``.

    Raises:
        InputError: a malformed item.
        UnknownNameError: the planner is not registered.
    """
    out: dict[str, dict[str, str]] = {}
    for item in items:
        head, sep, value = item.partition("=")
        planner, colon, name = head.partition(":")
        if not sep or not colon or not planner.strip() or not name.strip():
            raise InputError(f"--param {item!r}: expected PLANNER:NAME=VALUE, e.g. psbirrt:range=0.5")
        planner = planner.strip()
        if planner not in known:
            raise UnknownNameError(f"--param {item!r}: unknown planner {planner!r}; valid: {', '.join(known)}")
        out.setdefault(planner, {})[name.strip()] = value.strip()
    return out


def ablation_flags(registry_name: str) -> list[str]:
    """Boolean settings of a tamp or plugin planner documented as mechanisms (``"mechanism: ..."``) and on by
    default, in declaration order; [] for OMPL planners and planners without mechanisms."""
    from planners.registry import planner_settings

    settings = planner_settings(registry_name)
    if settings is None or not dataclasses.is_dataclass(settings):
        return []
    return [
        f.name
        for f in dataclasses.fields(settings)
        if f.default is True and str(f.metadata.get("doc", "")).startswith(_MECHANISM_DOC)
    ]


def resolve_planners(
    names: tuple[str, ...] | list[str],
    *,
    params: tuple[str, ...] | list[str] = (),
    ablate: bool = False,
    defaults: tuple[tuple[str, str], ...] = (),
) -> list[PlannerSpec]:
    """The planner configurations to benchmark, the reference first, each label once.

    Args:
        names: registry names, or ``all`` for the whole registry; empty means :data:`DEFAULT_PLANNERS`.
        params: ``planner:name=value`` settings (validated here by building each planner's settings).
        ablate: add ``<name>-no_<flag>`` for each mechanism flag of each selected tamp planner.
        defaults: ``(name, value)`` settings of every tamp planner that ``params`` does not set
            (``--paper-settings``).

    Raises:
        UnknownNameError: an unknown planner name (the message lists the registered names).
        InputError: a malformed or invalid parameter.
    """
    from planners import PlannerError, list_planners

    infos = {info.name: info for info in list_planners()}
    known = sorted(infos)
    requested: list[str] = []
    for name in names or DEFAULT_PLANNERS:
        if name == "all":
            requested += known
        elif name in infos:
            requested.append(name)
        else:
            raise UnknownNameError(f"unknown planner {name!r}; valid: all, {', '.join(known)}")
    ordered = [REFERENCE_PLANNER] + [n for n in dict.fromkeys(requested) if n != REFERENCE_PLANNER]
    by_planner = parse_params(params, known)
    for planner, settings in by_planner.items():
        if planner not in ordered:
            shown = ", ".join(f"{planner}:{k}={v}" for k, v in settings.items())
            raise InputError(
                f"--param {shown}: planner {planner} is not selected, so the setting would be ignored; "
                f"selected: {', '.join(ordered)} (add -p {planner})"
            )
    specs: list[PlannerSpec] = []
    for name in ordered:
        tamp = infos[name].kind != "ompl"  # built from PlannerSettings: tamp's planners and plugins
        given = {**dict(defaults), **by_planner.get(name, {})} if tamp else by_planner.get(name, {})
        base = PlannerSpec(name, name, tuple(sorted(given.items())), tamp)
        specs.append(base)
        if ablate and tamp:
            for flag in ablation_flags(name):
                values = {**given, flag: "false"}
                specs.append(PlannerSpec(f"{name}-no_{flag}", name, tuple(sorted(values.items())), tamp))
    for spec in specs:
        try:
            _validate(spec)
        except PlannerError as exc:
            raise InputError(f"planner {spec.label}: {exc}") from None
    return specs


def _validate(spec: PlannerSpec) -> None:
    """Build the settings of a tamp or plugin planner (or check OMPL parameter names) without OMPL objects."""
    from planners.registry import planner_settings

    settings_cls = planner_settings(spec.registry_name)
    if settings_cls is not None:
        settings_cls.from_params(dict(spec.params))
        return
    from planners import list_planners

    declared = {p.name for info in list_planners() if info.name == spec.registry_name for p in info.params}
    for name, _ in spec.params:
        if name not in declared:
            valid = ", ".join(sorted(declared)) or "none"
            raise InputError(f"unknown parameter {name!r} for {spec.registry_name}; valid: {valid}")
