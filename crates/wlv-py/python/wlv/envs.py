"""Gymnasium environments of wlv, and the native vector env.

``wlv/Level-v0``: keep the body level driving terrain 2 at 1.0 m/s with the robot's sensors
(the scenario ``learn-level``), a new sinewave terrain each episode. ``wlv/Course-v0``: follow
a course over rough ground (``learn-course``). Observations are what the robot measures
(:data:`OBSERVATION_NAMES`); actions are in -1..1 on top of the thesis's controller (see
:class:`WlvEnv`); the reward's terms are in each step's ``info["reward_terms"]``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _sets, _wlv

#: The observation's entries before the previous action (wlv_ctrl::policy::observe).
OBSERVATION_NAMES = (
    ["roll_rad", "pitch_rad", "gyro_x_rad_s", "gyro_y_rad_s", "gyro_z_rad_s"]
    + ["accel_x_m_s2", "accel_y_m_s2", "accel_z_m_s2"]
    + [f"{leg}_{j}_rad" for leg in ("fl", "fr", "rl", "rr") for j in ("hip", "knee")]
    + [f"{leg}_{j}_rad_s" for leg in ("fl", "fr", "rl", "rr") for j in ("hip", "knee")]
    + [f"{leg}_wheel_rad_s" for leg in ("fl", "fr", "rl", "rr")]
    + ["set_speed_m_s", "set_yaw_rate_rad_s", "height_error_m"]
)

#: The entries ``truth=True`` appends (ground truth: not on the robot).
TRUTH_NAMES = [
    "true_roll_rad",
    "true_pitch_rad",
    "true_vx_m_s",
    "true_vy_m_s",
    "true_vz_m_s",
    "true_wx_rad_s",
    "true_wy_rad_s",
    "true_z_m",
]

#: What each action kind's entries drive (each in -1..1).
ACTION_NAMES = {
    "posture": ["roll_offset (x 3 deg)", "pitch_offset (x 3 deg)", "height_offset (x 30 mm)"],
    "leg-torques": [
        f"{leg}_{j}_residual (x 20 N m)" for leg in ("fl", "fr", "rl", "rr") for j in ("hip", "knee")
    ],
    "torques": [
        f"{leg}_{j} (x peak)" for leg in ("fl", "fr", "rl", "rr") for j in ("hip", "knee", "wheel")
    ],
}


def _scenario(scenario: str | _wlv.Scenario, set) -> _wlv.Scenario:
    if isinstance(scenario, _wlv.Scenario):
        return scenario
    return _wlv.Scenario.load(str(scenario), _sets(set), None)


class WlvEnv(gym.Env):
    """One wlv simulation as a Gymnasium environment.

    Args:
        scenario: a scenario file or a bundled name (``learn-level``, ``learn-course``, or any
            without a ``[supervisor]``).
        variant: its variant: the controller under the policy (``attitude``: the thesis's
            with its Table 6-1 gains; ``skyhook-robust``).
        task: ``"level"`` (reward ``1 - 0.25 (roll^2 + pitch^2) [deg^2] - 0.02 |w_xy|^2
            - 0.05 mean(a^2)``) or ``"course"`` (plus ``min(v / v_set, 1.2) - 1 - 4 e^2``,
            ``e`` the true distance from the path, m). The rewards use the true state; the
            observations do not, unless ``truth``.
        action: ``"posture"`` (3: roll, pitch, height offsets on the controller's set point),
            ``"leg-torques"`` (8: residual hip and knee torques) or ``"torques"`` (12: every
            motor's torque, the controller off).
        every: control periods (1 ms each) a step; the action is held over them.
        terrain: ``"random"`` (a new terrain from each reset's seed) or ``"fixed"``.
        truth: append the true state to the observation (:data:`TRUTH_NAMES`).
        set: overrides of the scenario, as :func:`wlv.load` takes them.

    ``terminated`` when the run loop's failure rules fire (tipped over, the body on the
    ground, no progress) or the state diverges; ``truncated`` at the scenario's duration or
    past the terrain's end. Seeded resets are bit-identical.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        scenario: str | _wlv.Scenario = "learn-level",
        variant: str | None = "attitude",
        task: str = "level",
        action: str = "posture",
        every: int = 10,
        terrain: str = "random",
        truth: bool = False,
        set=None,
        render_mode: str | None = None,
    ) -> None:
        self._scenario = _scenario(scenario, set)
        self.core = _wlv.Env(self._scenario, variant, task, action, every, terrain, truth)
        self.observation_space = spaces.Box(
            -np.inf, np.inf, shape=(self.core.observations,), dtype=np.float32
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.core.actions,), dtype=np.float32)
        self.render_mode = render_mode
        self.period_s = self.core.period_s
        self.episode_seed: int | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        # a seed given is the episode's own (so env i of the vector env's reset(seed=s) is this
        # env's reset(seed=s + i)); without one, the next from the generator it seeded
        if seed is not None:
            self.episode_seed = int(seed) % 2**63
        else:
            self.episode_seed = int(self.np_random.integers(0, 2**63))
        obs = self.core.reset(self.episode_seed)
        return obs, {"episode_seed": self.episode_seed}

    def step(self, action):
        a = np.ascontiguousarray(action, dtype=np.float32).reshape(self.core.actions)
        return self.core.step(a)

    def episode_toml(self) -> str:
        """The simulation's configuration of the current episode, as TOML: ``wlv run`` it."""
        if self.episode_seed is None:
            raise RuntimeError("reset() first")
        return self.core.episode_toml(self.episode_seed)


class WlvVectorEnv(VectorEnv):
    """``num_envs`` wlv simulations stepped together in Rust, in parallel, the GIL released.

    Takes :class:`WlvEnv`'s arguments, and ``autoreset_mode`` (``AutoresetMode.NEXT_STEP``,
    the default, or ``SAME_STEP``: then ``info["final_obs"]`` and its mask ``_final_obs``
    hold the last observation of an episode that ended) and ``threads`` (0: one a core).
    Environment ``i`` of ``reset(seed=s)`` starts from seed ``s + i``.
    """

    def __init__(
        self,
        num_envs: int,
        scenario: str | _wlv.Scenario = "learn-level",
        variant: str | None = "attitude",
        task: str = "level",
        action: str = "posture",
        every: int = 10,
        terrain: str = "random",
        truth: bool = False,
        set=None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        threads: int = 0,
        render_mode: str | None = None,
    ) -> None:
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode: allowed NEXT_STEP, SAME_STEP")
        self._scenario = _scenario(scenario, set)
        name = "next-step" if mode == AutoresetMode.NEXT_STEP else "same-step"
        self.core = _wlv.VecEnv(
            self._scenario, num_envs, variant, task, action, every, terrain, truth, name, threads
        )
        self.metadata = {"autoreset_mode": mode, "render_modes": []}
        self.num_envs = num_envs
        self.render_mode = render_mode
        self.single_observation_space = spaces.Box(
            -np.inf, np.inf, shape=(self.core.observations,), dtype=np.float32
        )
        self.single_action_space = spaces.Box(
            -1.0, 1.0, shape=(self.core.actions,), dtype=np.float32
        )
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.period_s = self.core.period_s

    def reset(self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None):
        # Gymnasium's generator takes one integer: a list seeds it with its first
        first = seed[0] if isinstance(seed, (list, tuple)) and seed else seed
        super().reset(seed=None if first is None else int(first))
        if seed is None:
            seeds = [int(s) for s in self.np_random.integers(0, 2**63, size=self.num_envs)]
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            seeds = [int(s) for s in seed]
        return self.core.reset(seeds), {}

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float32).reshape(
            self.num_envs, self.core.actions
        )
        return self.core.step(a)


def register_envs() -> None:
    """Registers ``wlv/Level-v0`` and ``wlv/Course-v0`` with Gymnasium (done on ``import wlv``)."""
    for env_id, kwargs in (
        ("wlv/Level-v0", {"scenario": "learn-level", "task": "level"}),
        ("wlv/Course-v0", {"scenario": "learn-course", "task": "course", "terrain": "fixed"}),
    ):
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point="wlv.envs:WlvEnv",
            vector_entry_point="wlv.envs:WlvVectorEnv",
            kwargs=kwargs,
        )
