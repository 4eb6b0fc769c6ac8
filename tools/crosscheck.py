#!/usr/bin/env python3
"""wlv's plant against MuJoCo's, the same vehicle, controller and terrain: writes
docs/validation/crosscheck.md, crosscheck.csv and its plots.

    python tools/crosscheck.py [--out docs/validation] [--case terrain-2/attitude ...]

Needs the `wlv` package (crates/wlv-py, docs/python.md) with MuJoCo (`pip install mujoco`) and,
for the plots, matplotlib. Each case runs four times: wlv with its default tyre and with a
ball wheel, MuJoCo with the URDF's cylinder wheel and with a sphere (see `wlv.crosscheck`).
About 20 minutes on the 2-vCPU EPYC VM, nearly all of it MuJoCo's height-field contacts.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time

import wlv
from wlv import crosscheck

# (scenario, variant, what the case exercises)
CASES = [
    ("terrain-1", None, "scattered obstacles, VMC + IK (thesis 5.3.3)"),
    ("terrain-2", "ground-relative", "sinewave, both tracks alike, no attitude loop: pitch (6.4)"),
    ("terrain-2", "attitude", "sinewave, both tracks alike, the thesis's attitude loop (6.5)"),
    ("terrain-2", "skyhook-robust", "the same, the skyhook controller"),
    ("terrain-3", "ground-relative", "sinewave, tracks half a period apart, no attitude loop"),
    ("terrain-3", "attitude", "the same, the attitude loop holding the world height (6.6)"),
    ("terrain-3", "attitude-tuned", "the same, the tuned gains"),
    ("iso-road-c", "attitude", "an ISO 8608 class C road, tracks half correlated"),
    ("roll-test", None, "standing, roll set point ramped to 10 deg (thesis 5.2.3)"),
    ("step-test", "attitude", "standing, pitch set point stepped to 10 deg (thesis 6.3)"),
    ("turn-in-place", "attitude-tuned", "turning on the spot at 45 deg/s by skid steering"),
]

QUANTITIES = [
    ("max_abs_pitch_deg", "max abs pitch", "deg"),
    ("max_abs_roll_deg", "max abs roll", "deg"),
    ("mean_height_m", "mean body height", "m"),
    ("height_range_m", "body height range", "m"),
    ("peak_hip_torque_nm", "hip torque max", "N m"),
    ("p999_hip_torque_nm", "hip torque p99.9", "N m"),
    ("peak_knee_torque_nm", "knee torque max", "N m"),
    ("p999_knee_torque_nm", "knee torque p99.9", "N m"),
    ("peak_wheel_torque_nm", "wheel torque max", "N m"),
    ("p999_wheel_torque_nm", "wheel torque p99.9", "N m"),
]

# below these, a ratio says nothing (a level body's 0.001 deg of roll, a standing wheel's
# 0.2 N m): the figures are shown, not compared
FLOORS = {"deg": 0.05, "m": 0.002, "N m": 2.0}
# the aims where both engines model the same contact (ball against sphere)
AIMS = {"max_abs_roll_deg": 0.20, "p999_hip_torque_nm": 0.30, "p999_knee_torque_nm": 0.30}

# why a row differs by more than 10 %: (case prefix, quantity prefix, pairing or None for both,
# the cause's tag in crosscheck-reasons.md); the first rule that matches. A row beyond 10 % that
# none matches is marked "unexplained".
CAUSES = [
    ("turn-in-place", "", None, "sliding"),
    ("terrain-2/skyhook-robust", "max_abs_pitch", "ball", "squeeze"),
    ("roll-test", "height_range", "tyre", "edge"),
    ("", "max_abs_roll", "tyre", "shape"),
    ("", "peak_hip", None, "squeeze"),
    ("", "p999_hip", None, "squeeze"),
    ("", "peak_wheel", None, "squeeze"),
    ("", "p999_wheel", None, "squeeze"),
    ("", "peak_knee", None, "squeeze"),
    ("", "p999_knee", None, "squeeze"),
]


def cause(case: str, key: str, pairing: str, r: dict) -> str:
    if key.startswith("peak_"):
        # a single peak where the p99.9 agrees: a one-sample spike
        p999 = "p999_" + key[len("peak_"):]
        a, b = (r["wlv tyre"], r["MuJoCo cylinder"]) if pairing == "tyre" else (
            r["wlv ball"], r["MuJoCo sphere"])
        if a[p999] > 0 and abs(b[p999] / a[p999] - 1.0) <= 0.10:
            return "peak"
    for c, k, p, tag in CAUSES:
        if case.startswith(c) and key.startswith(k) and p in (None, pairing):
            return tag
    return "unexplained"


# the runs of a case: (column, engine, wheel)
RUNS = [
    ("wlv tyre", "wlv", "tyre"),
    ("MuJoCo cylinder", "mujoco", "cylinder"),
    ("wlv ball", "wlv", "ball"),
    ("MuJoCo sphere", "mujoco", "sphere"),
]


def run_case(scenario_name: str, variant: str | None) -> dict:
    out = {}
    for wheel_wlv, wheel_mj in (("tyre", "cylinder"), ("ball", "sphere")):
        s = wlv.load(scenario_name, set={"plant.wheel.model": wheel_wlv}, variant=variant)
        r = crosscheck.run(s, variant, wheel=wheel_mj, contact="matched")
        out[f"wlv {wheel_wlv}"] = r["wlv"]
        out[f"MuJoCo {wheel_mj}"] = r["mujoco"]
        out[f"series {wheel_wlv}"] = r["series"]
        out["outcome " + wheel_wlv] = r["outcome"]
        out["window_s"] = r["window_s"]
        out["ground"] = r["ground"]
        out[f"solref {wheel_mj}"] = r["series"]["mujoco"]["solref"]
    return out


def ratio(a: float, b: float, unit: str) -> float | None:
    """b / a, or None where both are below the unit's floor."""
    if max(abs(a), abs(b)) < FLOORS[unit]:
        return None
    return b / a if a != 0 else float("inf")


def fmt(v: float, unit: str) -> str:
    if unit == "m":
        return f"{v * 1000:.1f} mm"
    if unit == "deg":
        return f"{v:.3f}"
    return f"{v:.1f}"


def fmt_ratio(r: float | None) -> str:
    if r is None:
        return "(below floor)"
    mark = " **" if abs(r - 1.0) > 0.10 else ""
    return f"{r:.2f}{mark}"


def plots(results: dict, out_dir: str) -> list[str]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plots", file=sys.stderr)
        return []
    made = []
    panels = [
        ("terrain-2/attitude", "pitch_deg", None, "pitch (deg)"),
        ("terrain-3/attitude-tuned", "roll_deg", None, "roll (deg)"),
        ("terrain-3/attitude-tuned", "torque_nm", 1, "FL knee torque (N m)"),
        ("turn-in-place/attitude-tuned", "torque_nm", 0, "FL hip torque (N m)"),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.6 * len(panels)))
    for ax, (case, key, col, label) in zip(axes, panels):
        if case not in results:
            continue
        for wheel, style in (("tyre", "-"), ("ball", ":")):
            series = results[case][f"series {wheel}"]
            for engine, color in (("wlv", "tab:blue"), ("mujoco", "tab:red")):
                s = series[engine]
                y = s[key] if col is None else s[key][:, col]
                name = {"wlv": f"wlv {wheel}", "mujoco": "MuJoCo " + (
                    "cylinder" if wheel == "tyre" else "sphere")}[engine]
                ax.plot(s["t_s"], y, style, color=color, lw=0.8, label=name)
        ax.set_title(f"{case}: {label}", fontsize=9)
        ax.set_xlabel("t (s)", fontsize=8)
        ax.tick_params(labelsize=8)
        ax.legend(fontsize=7, ncol=4)
    fig.tight_layout()
    path = os.path.join(out_dir, "crosscheck.png")
    fig.savefig(path + ".tmp.png", dpi=110)
    os.replace(path + ".tmp.png", path)
    made.append(path)
    return made


def write_json(results: dict, elapsed_s: float, path: str) -> None:
    """The figures without the series, to render the report again (`--render`)."""
    keep = {
        case: {k: v for k, v in r.items() if not k.startswith("series")}
        for case, r in results.items()
    }
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump({"cases": keep, "elapsed_s": elapsed_s}, f, indent=1)
    os.replace(tmp, path)


def write_csv(results: dict, path: str) -> None:
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["case", "quantity", "unit"] + [c for c, _, _ in RUNS])
        for case, r in results.items():
            for key, _, unit in QUANTITIES:
                w.writerow([case, key, unit] + [f"{r[c][key]:.6g}" for c, _, _ in RUNS])
    os.replace(tmp, path)


def write_report(results: dict, path: str, elapsed_s: float, reasons: str) -> None:
    lines = [
        "# Cross-check: wlv's plant against MuJoCo's",
        "",
        "Generated by `python tools/crosscheck.py` (wlv "
        f"{wlv.__version__}, MuJoCo {__import__('mujoco').__version__}, {elapsed_s / 60:.0f} min "
        "on the 2-vCPU AMD EPYC VM). Each case is a bundled scenario run by wlv and by MuJoCo: "
        "the same vehicle (MuJoCo's model is wlv's URDF export), the same robot software "
        "(`wlv.Robot`: the scenario's controller fed what ideal sensors read in MuJoCo once a "
        "control period), the same terrain (a height field of wlv's exact ground heights), the "
        "same start, motor limits, friction, rolling resistance and contact stiffness (see "
        "`wlv.crosscheck` for what is matched and what is not). Figures are over wlv's metrics "
        "window with summary.json's definitions; ratios are MuJoCo / wlv, marked ** beyond 10 %.",
        "",
        "Two pairings: **wlv tyre / MuJoCo cylinder** is each engine's best wheel (wlv's default "
        "ball with a tread, MuJoCo's true cylinder from the URDF); **wlv ball / MuJoCo sphere** "
        "is the same contact shape in both, where the engines model the same thing. The aims "
        "(roll within 20 %, hip and knee torque p99.9 within 30 %) apply to the second.",
        "",
    ]
    misses = []
    unexplained = []
    for case, r in results.items():
        lines += [f"## `{case}`", "", f"{r['what']}. Ground: {r['ground']}; window "
                  f"{r['window_s'][0]:.2f}-{r['window_s'][1]:.2f} s; MuJoCo's contact solref "
                  f"(time constant s, damping ratio): cylinder {fmt_pair(r['solref cylinder'])}, "
                  f"sphere {fmt_pair(r['solref sphere'])}; wlv's outcome: {r['outcome tyre']}.", ""]
        lines.append("| quantity | wlv tyre | MuJoCo cylinder | ratio | wlv ball | MuJoCo sphere | "
                     "ratio | why |")
        lines.append("|---|---|---|---|---|---|---|---|")
        for key, name, unit in QUANTITIES:
            a, b = r["wlv tyre"][key], r["MuJoCo cylinder"][key]
            c, d = r["wlv ball"][key], r["MuJoCo sphere"][key]
            r1, r2 = ratio(a, b, unit), ratio(c, d, unit)
            u = "" if unit == "m" else f" ({unit})"
            why = sorted({
                cause(case, key, pairing, r)
                for pairing, rr in (("tyre", r1), ("ball", r2))
                if rr is not None and abs(rr - 1.0) > 0.10
            })
            if "unexplained" in why:
                unexplained.append(f"`{case}` {name}")
            lines.append(f"| {name}{u} | {fmt(a, unit)} | {fmt(b, unit)} | {fmt_ratio(r1)} | "
                         f"{fmt(c, unit)} | {fmt(d, unit)} | {fmt_ratio(r2)} | "
                         f"{', '.join(why)} |")
            if key in AIMS and r2 is not None and abs(r2 - 1.0) > AIMS[key]:
                misses.append(f"`{case}` {name}: {r2:.2f} (aim within {AIMS[key]:.0%})")
        lines.append("")
    lines += ["## Against the aims (ball against sphere)", ""]
    lines += [f"- {m}" for m in misses] if misses else ["- every case within the aims"]
    lines += ["", "Differences beyond 10 % that no cause below explains: "
              + (", ".join(unexplained) if unexplained else "none") + "."]
    lines += ["", reasons.strip(), ""]
    if os.path.exists(os.path.join(os.path.dirname(path), "crosscheck.png")):
        lines += ["![wlv and MuJoCo over time](crosscheck.png)", ""]
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines))
    os.replace(tmp, path)


def fmt_pair(p) -> str:
    return f"({p[0]:.4f}, {p[1]:.1f})"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/validation")
    ap.add_argument("--case", action="append", help="scenario/variant (default: all)")
    ap.add_argument(
        "--reasons",
        default=os.path.join(os.path.dirname(__file__), "crosscheck-reasons.md"),
        help="the hand-written reasons for the differences, appended to the report",
    )
    ap.add_argument(
        "--render",
        action="store_true",
        help="write the report again from OUT/crosscheck.json, without running (no plot)",
    )
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    reasons = open(args.reasons).read() if os.path.exists(args.reasons) else ""
    if args.render:
        with open(os.path.join(args.out, "crosscheck.json")) as f:
            saved = json.load(f)
        write_report(saved["cases"], os.path.join(args.out, "crosscheck.md"),
                     saved["elapsed_s"], reasons)
        return 0
    t0 = time.time()
    results = {}
    for scenario, variant, what in CASES:
        case = f"{scenario}/{variant}" if variant else scenario
        if args.case and case not in args.case:
            continue
        t = time.time()
        results[case] = run_case(scenario, variant)
        results[case]["what"] = what
        print(f"{case}: {time.time() - t:.0f} s", file=sys.stderr)
    elapsed = time.time() - t0
    write_csv(results, os.path.join(args.out, "crosscheck.csv"))
    write_json(results, elapsed, os.path.join(args.out, "crosscheck.json"))
    plots(results, args.out)
    write_report(results, os.path.join(args.out, "crosscheck.md"), elapsed, reasons)
    return 0


if __name__ == "__main__":
    sys.exit(main())
