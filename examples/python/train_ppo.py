"""Trains a PPO policy on wlv/Level-v0 (stable-baselines3, CPU) and exports it for wlv.

    pip install "wlv[learn]"        # or: maturin develop -m crates/wlv-py/Cargo.toml
    python examples/python/train_ppo.py --minutes 30 --out policies/level

It trains a residual on top of a controller of the scenario `learn-level` (terrain 2 at
1.0 m/s with the robot's sensors; each episode a new sinewave), on wlv's native vector env
through the stable-baselines3 adapter, then writes:

- `<out>.zip`: the stable-baselines3 model, `<out>.norm.pkl` its observation normalisation;
- `<out>.json`: the policy for wlv (`[policy] file = ...` in a scenario, the CLI, the MCU):
  the actor's layers with the observation normalisation folded into the first;
- `<out>-curve.csv`: the learning curve (environment steps, mean episode return, mean
  episode max |pitch|).

It checks the export: wlv's reading of the file (`wlv.Policy`, the f32 network the CLI and the
MCU run) against the torch actor, and prints their largest difference.

The evaluation (which policy beats which, on unseen terrains) is `evaluate_policy.py`'s.
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecNormalize

import wlv
from wlv.sb3 import Sb3VecEnv


class Curve(BaseCallback):
    """Records the learning curve and stops at the time budget."""

    def __init__(self, minutes: float, path: Path) -> None:
        super().__init__()
        self.deadline = time.monotonic() + 60.0 * minutes
        self.rows: list[tuple[int, float, float, float]] = []
        self.returns: list[float] = []
        self.pitches: list[float] = []
        self.path = path
        self.start = time.monotonic()

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            ep = info.get("episode")
            if ep is not None:
                self.returns.append(ep["r"])
                self.pitches.append(ep["max_abs_pitch_deg"])
        return time.monotonic() < self.deadline

    def _on_rollout_end(self) -> None:
        if self.returns:
            row = (
                self.num_timesteps,
                time.monotonic() - self.start,
                float(np.mean(self.returns[-50:])),
                float(np.mean(self.pitches[-50:])),
            )
            self.rows.append(row)
            print(f"steps {row[0]:>8}  {row[1]:6.0f} s  return {row[2]:8.2f}  max|pitch| {row[3]:.3f} deg", flush=True)
            with self.path.open("w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["env_steps", "wall_s", "mean_return", "mean_max_abs_pitch_deg"])
                w.writerows(self.rows)


def export(model: PPO, norm: VecNormalize, meta: dict, path: Path) -> None:
    """The actor as wlv's policy file: obs -> tanh layers -> action mean, normalisation folded."""
    policy = model.policy
    linears = [m for m in policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    linears.append(policy.action_net)
    mean = norm.obs_rms.mean.astype(np.float64)
    std = np.sqrt(norm.obs_rms.var.astype(np.float64) + norm.epsilon)
    params: list[float] = []
    widths = [linears[0].in_features]
    for i, layer in enumerate(linears):
        w = layer.weight.detach().double().numpy()
        b = layer.bias.detach().double().numpy()
        if i == 0:
            # W ((x - mean) / std) + b = (W / std) x + (b - W (mean / std))
            b = b - w @ (mean / std)
            w = w / std
        params.extend(w.astype(np.float32).ravel().tolist())
        params.extend(b.astype(np.float32).ravel().tolist())
        widths.append(layer.out_features)
    doc = {
        "format": "wlv-policy",
        "version": 1,
        "action": meta["action"],
        "every": meta["every"],
        "activation": "tanh",
        "widths": widths,
        "params": params,
        "trained": meta,
    }
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc))
    tmp.replace(path)


def check_export(model: PPO, norm: VecNormalize, path: Path) -> float:
    """The largest difference between wlv's reading of the file and the torch actor's action
    mean, over observations drawn around the normalisation's statistics."""
    rng = np.random.default_rng(1)
    mean, std = norm.obs_rms.mean, np.sqrt(norm.obs_rms.var + norm.epsilon)
    obs = (mean + std * rng.normal(size=(256, mean.size))).astype(np.float32)
    with torch.no_grad():
        t = torch.as_tensor(norm.normalize_obs(obs), dtype=torch.float32)
        want = model.policy.get_distribution(t).distribution.mean.numpy()
    got = wlv.Policy.load(path).forward(obs)
    return float(np.max(np.abs(got - want)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variant", default="skyhook-robust", help="the controller under the policy")
    ap.add_argument("--action", default="leg-torques", choices=["posture", "leg-torques"])
    ap.add_argument("--every", type=int, default=10, help="control periods a policy step")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--threads", type=int, default=0, help="0: one a core")
    ap.add_argument("--minutes", type=float, default=30.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--log-std", type=float, default=-2.0, help="initial log std of the actions")
    ap.add_argument(
        "--no-residual-init",
        dest="residual_init",
        action="store_false",
        help="start from random last-layer weights, not from the controller under the policy",
    )
    ap.add_argument("--out", type=Path, default=Path("policies/level"))
    args = ap.parse_args()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(1)

    venv = Sb3VecEnv(
        args.envs,
        seed=args.seed,
        scenario="learn-level",
        variant=args.variant,
        action=args.action,
        every=args.every,
        terrain="random",
        threads=args.threads,
    )
    # observations normalised (folded into the exported layer), no clipping so the fold is
    # exact; rewards scaled for PPO's value function
    norm = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=1e9, gamma=0.99)
    model = PPO(
        "MlpPolicy",
        norm,
        n_steps=256,
        batch_size=512,
        n_epochs=5,
        learning_rate=3e-4,
        gamma=0.99,
        gae_lambda=0.95,
        clip_range=0.2,
        ent_coef=0.0,
        policy_kwargs={"net_arch": [64, 64], "log_std_init": args.log_std},
        seed=args.seed,
        device="cpu",
        verbose=0,
    )
    if args.residual_init:
        # the last layer starts at zero: the first policy is the controller under it, and
        # learning moves away from it only where that pays
        with torch.no_grad():
            model.policy.action_net.weight.zero_()
            model.policy.action_net.bias.zero_()
    curve = Curve(args.minutes, args.out.with_name(args.out.name + "-curve.csv"))
    start = time.monotonic()
    model.learn(total_timesteps=10**9, callback=curve)
    wall = time.monotonic() - start
    model.save(args.out.with_suffix(".zip"))
    norm.save(str(args.out.with_suffix(".norm.pkl")))
    meta = {
        "scenario": "learn-level",
        "variant": args.variant,
        "action": args.action,
        "every": args.every,
        "env_steps": int(model.num_timesteps),
        "wall_s": round(wall, 1),
        "envs": args.envs,
        "seed": args.seed,
        "algorithm": "PPO (stable-baselines3), MlpPolicy 64x64 tanh",
    }
    export(model, norm, meta, args.out.with_suffix(".json"))
    gap = check_export(model, norm, args.out.with_suffix(".json"))
    print(f"the exported policy (wlv's f32 Mlp) against the torch actor: largest difference {gap:.2e}")
    print(f"trained {model.num_timesteps} env steps in {wall:.0f} s; wrote {args.out}.json")


if __name__ == "__main__":
    main()
