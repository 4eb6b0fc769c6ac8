"""A gain sweep from Python with Dask: wlv runs on Dask's threads, in parallel, because
``wlv.run`` releases the GIL while it simulates.

    pip install "dask>=2024"        # the `sweep` extra: pip install "wlv[sweep]"
    python examples/python/sweep_dask.py --workers 2

It sweeps the skyhook legs' damping (`controller.skyhook.kdz`) of the scenario `learn-level`'s
`skyhook-robust` (terrain 2 at 1.0 m/s, the robot's real sensors and AHRS) and prints each
value's max |pitch|, peak hip torque and outcome, then the same sweep run one at a time, so
that the speed-up of the threads is measured in the same process. A design parameter sweeps
the same way (`plant.body.mass_kg`, `plant.geometry.thigh_m` with `controller.geometry...`).
"""

from __future__ import annotations

import argparse
import time

import dask

import wlv


def one(kdz: float) -> dict:
    r = wlv.run("learn-level", set={"controller.skyhook.kdz": kdz}, variant="skyhook-robust")
    m = r["metrics"]
    return {
        "kdz": kdz,
        "outcome": r["outcome"],
        "max_abs_pitch_deg": m["max_abs_pitch_deg"],
        "peak_hip_torque_nm": m["peak_hip_torque_nm"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--values", type=float, nargs="+", default=[float(v) for v in range(500, 6001, 500)])
    args = ap.parse_args()

    start = time.perf_counter()
    tasks = [dask.delayed(one)(v) for v in args.values]
    rows = dask.compute(*tasks, scheduler="threads", num_workers=args.workers)
    parallel = time.perf_counter() - start

    print(f"{'kdz N s/m':>10} {'max|pitch| deg':>15} {'peak hip N m':>13}  outcome")
    for r in rows:
        print(f"{r['kdz']:10.0f} {r['max_abs_pitch_deg']:15.3f} {r['peak_hip_torque_nm']:13.1f}  {r['outcome']}")
    best = min((r for r in rows if r["outcome"] == "completed"), key=lambda r: r["max_abs_pitch_deg"], default=None)
    if best is not None:
        print(f"lowest max |pitch|: kdz = {best['kdz']:.0f} N s/m ({best['max_abs_pitch_deg']:.3f} deg)")

    start = time.perf_counter()
    serial = [one(v) for v in args.values]
    one_at_a_time = time.perf_counter() - start
    same = all(a == b for a, b in zip(rows, serial))
    print(
        f"{len(rows)} runs: {parallel:.1f} s on {args.workers} Dask threads, {one_at_a_time:.1f} s "
        f"one at a time ({one_at_a_time / parallel:.2f}x); the same results: {same}"
    )


if __name__ == "__main__":
    main()
