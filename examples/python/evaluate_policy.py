"""Evaluates a trained policy against the controllers it must beat, on terrains it never saw.

    python examples/python/evaluate_policy.py scenarios/policies/level-residual.json

Each controller drives the scenario `learn-level` (1.0 m/s, the robot's real sensors and AHRS)
over terrain 2 itself (five 0.4 m, 80 mm peak-to-peak sine periods) and over `--terrains`
sinewaves drawn here from `--seed` (wavelength 0.3-0.8 m, amplitude 10-40 mm, the left track's
lead 0-0.5 periods: the training's ranges, from another generator, so none is a training
episode's): the thesis's controller with its Table 6-1 gains (`attitude`), the design study's
`skyhook-robust`, and the policy on top of the controller it was trained on, run by wlv itself
(`[policy] file`, wlv-ctrl's Mlp: what the CLI and the MCU run). It prints the max |pitch| and
|roll| of each (the scenario's metrics window) and their outcome, and writes them as CSV.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

import wlv

CONTROLLERS = ("attitude", "skyhook-robust", "policy")


def terrains(count: int, seed: int) -> list[tuple[str, dict]]:
    """Terrain 2, then `count` sinewaves of the training's ranges."""
    out = [("terrain-2", {})]
    rng = np.random.default_rng(seed)
    for i in range(count):
        wl = float(rng.uniform(0.3, 0.8))
        amp = float(rng.uniform(0.010, 0.040))
        lead = float(rng.uniform(0.0, 0.5))
        out.append(
            (
                f"sine-{i}",
                {
                    "terrain.wavelength_m": round(wl, 4),
                    "terrain.amplitude_m": round(amp, 4),
                    "terrain.left_lead_periods": round(lead, 3),
                    # about the same length as terrain 2's 2 m
                    "terrain.periods": max(2, int(round(2.0 / wl))),
                },
            )
        )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("policy", type=Path, help="a policy file (train_ppo.py's .json)")
    ap.add_argument("--terrains", type=int, default=20)
    ap.add_argument("--seed", type=int, default=2027)
    ap.add_argument("--out", type=Path, default=None, help="CSV (default: beside the policy)")
    args = ap.parse_args()
    meta = json.loads(args.policy.read_text()).get("trained", {})
    base = meta.get("variant", "skyhook-robust")
    out = args.out or args.policy.with_name(args.policy.stem + "-eval.csv")
    rows = []
    for name, sets in terrains(args.terrains, args.seed):
        for ctrl in CONTROLLERS:
            s = dict(sets)
            variant = ctrl
            if ctrl == "policy":
                variant = base
                s["policy.file"] = str(args.policy.resolve())
            r = wlv.run("learn-level", set=s, variant=variant)
            m = r["metrics"]
            rows.append(
                {
                    "terrain": name,
                    "controller": ctrl,
                    "outcome": r["outcome"],
                    "max_abs_pitch_deg": m["max_abs_pitch_deg"],
                    "max_abs_roll_deg": m["max_abs_roll_deg"],
                }
            )
        line = "  ".join(
            f"{r['controller']} {r['max_abs_pitch_deg']:.3f}" for r in rows[-len(CONTROLLERS):]
        )
        print(f"{name:10s} max|pitch| deg: {line}", flush=True)
    tmp = out.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    tmp.replace(out)
    print("\nover the drawn terrains (terrain 2 apart):")
    for ctrl in CONTROLLERS:
        p = np.array([r["max_abs_pitch_deg"] for r in rows if r["controller"] == ctrl and r["terrain"] != "terrain-2"])
        t2 = next(r for r in rows if r["controller"] == ctrl and r["terrain"] == "terrain-2")
        bad = sum(1 for r in rows if r["controller"] == ctrl and r["outcome"] != "completed")
        print(
            f"  {ctrl:15s} terrain 2: {t2['max_abs_pitch_deg']:.3f} deg ({t2['outcome']});  "
            f"drawn: mean {p.mean():.3f}, median {np.median(p):.3f}, worst {p.max():.3f} deg;  "
            f"not completed: {bad}"
        )
    pol = {r["terrain"]: r["max_abs_pitch_deg"] for r in rows if r["controller"] == "policy"}
    for ctrl in ("attitude", "skyhook-robust"):
        other = {r["terrain"]: r["max_abs_pitch_deg"] for r in rows if r["controller"] == ctrl}
        wins = sum(1 for k in pol if pol[k] < other[k])
        print(f"  the policy's max |pitch| is below {ctrl}'s on {wins} of {len(pol)} terrains")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
