"""Plots a learning curve written by train_ppo.py (`<out>-curve.csv`) as a PNG beside it.

    pip install matplotlib
    python examples/python/plot_curve.py docs/python-level-residual-curve.csv

Two panels over environment steps: the mean episode return and the mean episode max |pitch|
(each over the last 50 episodes), with the wall-clock minutes on the top axis.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("curve", type=Path)
    ap.add_argument("--out", type=Path, default=None, help="PNG (default: beside the CSV)")
    args = ap.parse_args()
    with args.curve.open() as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    steps = [r["env_steps"] / 1e6 for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), dpi=110)
    top.plot(steps, [r["mean_return"] for r in rows], color="tab:blue")
    top.set_ylabel("mean episode return")
    bottom.plot(steps, [r["mean_max_abs_pitch_deg"] for r in rows], color="tab:red")
    bottom.set_ylabel("mean episode max |pitch|, deg")
    bottom.set_xlabel("environment steps, millions")
    minutes = rows[-1]["wall_s"] / 60.0
    top.set_title(f"PPO on wlv/Level-v0: {rows[-1]['env_steps']:,.0f} env steps in {minutes:.0f} min")
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    out = args.out or args.curve.with_suffix(".png")
    tmp = out.with_suffix(".tmp.png")
    fig.savefig(tmp)
    tmp.replace(out)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
