"""wlv from Python: design, control and simulate wheel-legged vehicles.

Scenarios load and run as with the ``wlv`` command (the same files, the same errors), a
simulation steps by hand, and ``gymnasium.make("wlv/Level-v0")`` / ``gymnasium.make_vec(
"wlv/Level-v0", num_envs=N)`` give learning environments stepped in Rust (see docs/python.md).

    >>> import wlv
    >>> result = wlv.run("terrain-2", set={"duration_s": 1.0}, variant="attitude")
    >>> result["outcome"]
    'completed'
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import Any

from ._wlv import (
    REWARD_TERMS,
    Policy,
    Robot,
    Scenario,
    ScenarioError,
    Simulation,
    SimulationError,
    __version__,
    scenarios,
)

__all__ = [
    "REWARD_TERMS",
    "Policy",
    "Robot",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "SimulationError",
    "__version__",
    "load",
    "run",
    "scenarios",
    "toml_value",
]


def toml_value(value: Any) -> str:
    """``value`` written as TOML, as the right-hand side of a ``--set key=value``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, Sequence):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if hasattr(value, "tolist"):  # a NumPy scalar or array
        return toml_value(value.tolist())
    raise TypeError(f"cannot write {type(value).__name__} {value!r} as a TOML value")


def _sets(set: Mapping[str, Any] | Sequence[str] | None) -> list[str]:
    if set is None:
        return []
    if isinstance(set, Mapping):
        return [f"{k}={toml_value(v)}" for k, v in set.items()]
    return [str(s) for s in set]


def load(
    path: str,
    set: Mapping[str, Any] | Sequence[str] | None = None,
    variant: str | None = None,
) -> Scenario:
    """A scenario file, or a bundled scenario by name, with overrides.

    ``set`` is a dict of field paths to values (``{"duration_s": 2.0, "controller.mode":
    "attitude"}``) or a list of ``"key=value"`` strings as ``wlv run --set`` takes them.
    Raises :class:`ScenarioError` naming the file, the field and the allowed range.
    """
    return Scenario.load(str(path), _sets(set), variant)


def run(
    path: str | Scenario,
    set: Mapping[str, Any] | Sequence[str] | None = None,
    variant: str | None = None,
    out_dir: str | None = None,
) -> dict[str, Any]:
    """Runs one variant of a scenario (default: its first) with the GIL released.

    Returns a dict: ``outcome`` ("completed", "unhealthy" or "failed"), ``failure``,
    ``health``, ``metrics`` (the names of summary.json), ``files`` and ``mcap`` (with
    ``out_dir``), and ``series``: NumPy arrays of the logged samples.
    """
    scenario = path if isinstance(path, Scenario) else load(path, set, variant)
    return scenario.run(variant, None if out_dir is None else str(out_dir))


try:  # the environments need Gymnasium; the library above does not
    from .envs import register_envs as _register_envs
except ImportError:  # pragma: no cover - gymnasium missing
    pass
else:
    _register_envs()
