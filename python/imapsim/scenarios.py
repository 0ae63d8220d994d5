"""Scenario arguments: a path to a scenario YAML or a data file, or the name of a shipped one."""
import json
import os
from pathlib import Path

from imapsim import _core

# The repository this package was built from: the shipped scenarios/ live there.
_SOURCE_DIR = Path(os.environ.get("IMAPSIM_SOURCE_DIR") or _core.source_dir())


def scenario_path(name):
    """The path of a shipped scenario ("default", "lane_change", "planning/01_...") or `name` itself
    when it is an existing file."""
    p = Path(name)
    if p.exists():
        return str(p)
    for candidate in (_SOURCE_DIR / "scenarios" / f"{name}.yaml", _SOURCE_DIR / "scenarios" / name):
        if candidate.is_file():
            return str(candidate)
    raise FileNotFoundError(f"{name}: no such scenario file or shipped scenario (working directory {os.getcwd()})")


def load_config(scenario, overrides):
    """The engine config of `scenario` with keyword `overrides` merged in (checked by the engine)."""
    path = scenario_path(os.fspath(scenario)) if ":" not in os.fspath(scenario) else os.fspath(scenario)
    try:
        text = json.dumps(overrides, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{scenario}: overrides must be plain numbers, strings, lists and dicts: {e}") from None
    return _core.load_config(path, text)


def control_arguments(controlled):
    """(mode, names) of the engine for the `controlled` argument: "all", "ego" or agent names."""
    if isinstance(controlled, str):
        if controlled not in ("all", "ego"):
            raise ValueError(f"controlled must be 'all', 'ego' or a list of agent names, got {controlled!r}")
        return controlled, []
    names = [str(n) for n in controlled]
    return "ids", names
