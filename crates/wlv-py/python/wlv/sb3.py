"""stable-baselines3 on wlv's native vector env (the ``learn`` extra).

stable-baselines3 trains on its own ``VecEnv`` interface (autoreset inside ``step_wait``, the
last observation of an ended episode in ``infos[i]["terminal_observation"]``), not on
Gymnasium's ``VectorEnv``. :class:`Sb3VecEnv` is the thin adapter: it runs
:class:`wlv.envs.WlvVectorEnv` in its same-step autoreset mode, in place of ``SubprocVecEnv``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from .envs import WlvVectorEnv


class Sb3VecEnv(VecEnv):
    """``num_envs`` wlv environments for stable-baselines3 (takes WlvVectorEnv's arguments)."""

    def __init__(self, num_envs: int, seed: int = 0, **kwargs: Any) -> None:
        kwargs["autoreset_mode"] = AutoresetMode.SAME_STEP
        self.venv = WlvVectorEnv(num_envs, **kwargs)
        super().__init__(
            num_envs, self.venv.single_observation_space, self.venv.single_action_space
        )
        self._seed = seed
        self._actions: np.ndarray | None = None
        self._returns = np.zeros(num_envs)
        self._lengths = np.zeros(num_envs, dtype=np.int64)

    def reset(self):
        obs, _ = self.venv.reset(seed=self._seed)
        self._returns[:] = 0
        self._lengths[:] = 0
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self):
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions)
        dones = terminated | truncated
        self._returns += rewards
        self._lengths += 1
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            infos[i]["episode"] = {
                "r": float(self._returns[i]),
                "l": int(self._lengths[i]),
                "max_abs_pitch_deg": float(info["episode_max_abs_pitch_deg"][i]),
            }
            self._returns[i] = 0
            self._lengths[i] = 0
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        pass

    def seed(self, seed: int | None = None):
        self._seed = 0 if seed is None else seed
        return [self._seed + i for i in range(self.num_envs)]

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        raise NotImplementedError("wlv's environments run in Rust: no per-env Python methods")

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._indices(indices))

    def _indices(self, indices):
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return indices
