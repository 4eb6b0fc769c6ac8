"""Type stubs of wlv's extension module (wlv._wlv), for editors and type checkers."""

import os
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
REWARD_TERMS: list[str]

class ScenarioError(ValueError):
    """A scenario that cannot be used: the file, the field and the allowed range."""

class SimulationError(RuntimeError):
    """A run or an environment that cannot go on."""

def scenarios() -> list[str]:
    """The bundled scenarios' names."""

class Scenario:
    @staticmethod
    def load(path: str, set: list[str] = ..., variant: str | None = None) -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def variants(self) -> list[str]: ...
    @property
    def overrides(self) -> list[str]: ...
    @property
    def text(self) -> str: ...
    def config_toml(self, variant: str | None = None) -> str: ...
    def run(self, variant: str | None = None, out_dir: str | None = None) -> dict[str, Any]: ...
    def urdf(self, variant: str | None = None) -> str:
        """The vehicle as URDF (`wlv urdf`)."""
    def ground_height(
        self,
        x: npt.NDArray[np.float64],
        y: npt.NDArray[np.float64],
        variant: str | None = None,
    ) -> npt.NDArray[np.float64]:
        """The ground's exact height (m) at each point (x[i], y[i]): 1-D float64 arrays."""

class Policy:
    """A policy file as wlv runs it (wlv-ctrl's Mlp, f32)."""
    @staticmethod
    def load(path: str | os.PathLike[str]) -> Policy: ...
    def forward(self, observations: npt.NDArray[np.float32]) -> npt.NDArray[np.float32]:
        """The network's output for each row (n x inputs), before the clamp to -1..1."""
    @property
    def action(self) -> str: ...
    @property
    def every(self) -> int: ...
    @property
    def inputs(self) -> int: ...
    @property
    def outputs(self) -> int: ...

class Robot:
    """A scenario's robot software, sensor model and operator, for a plant that is not wlv's."""
    def __init__(self, scenario: Scenario, variant: str | None = None) -> None: ...
    @property
    def time_s(self) -> float: ...
    @property
    def control_dt_s(self) -> float: ...
    @property
    def physics_dt_s(self) -> float: ...
    def step(
        self,
        attitude_rad: list[float],
        angular_velocity_rad_s: list[float],
        linear_acceleration_m_s2: list[float],
        velocity_m_s: list[float],
        joint_angle_rad: list[float],
        joint_speed_rad_s: list[float],
    ) -> npt.NDArray[np.float64]:
        """One control step from ideal readings; the twelve torques asked (motor_index order)."""
    def motor_torques(
        self, asked: list[float], joint_speed_rad_s: list[float]
    ) -> npt.NDArray[np.float64]:
        """The torques the plant's motors give at these speeds."""
    def report(self) -> dict[str, Any]:
        """The last step's set point and status."""

class Simulation:
    def __init__(self, scenario: Scenario, variant: str | None = None) -> None: ...
    def step(self, n: int = 1) -> bool: ...
    @property
    def time_s(self) -> float: ...
    @property
    def physics_dt_s(self) -> float: ...
    def set_external_force(self, force_n: tuple[float, float, float] | list[float]) -> None: ...
    def sample(self) -> dict[str, Any]: ...

class Env:
    def __init__(
        self,
        scenario: Scenario,
        variant: str | None = None,
        task: str = "level",
        action: str = "posture",
        every: int = 10,
        terrain: str = "fixed",
        truth: bool = False,
    ) -> None: ...
    @property
    def observations(self) -> int: ...
    @property
    def actions(self) -> int: ...
    @property
    def period_s(self) -> float: ...
    def reset(self, seed: int) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: npt.NDArray[np.float32]
    ) -> tuple[npt.NDArray[np.float32], float, bool, bool, dict[str, Any]]: ...
    def episode_toml(self, seed: int) -> str: ...

class VecEnv:
    def __init__(
        self,
        scenario: Scenario,
        num_envs: int,
        variant: str | None = None,
        task: str = "level",
        action: str = "posture",
        every: int = 10,
        terrain: str = "fixed",
        truth: bool = False,
        autoreset: str = "next-step",
        threads: int = 0,
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def observations(self) -> int: ...
    @property
    def actions(self) -> int: ...
    @property
    def period_s(self) -> float: ...
    @property
    def threads(self) -> int: ...
    def reset(self, seeds: list[int]) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.NDArray[np.float32]
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        dict[str, Any],
    ]: ...
