#!/usr/bin/env python3
"""MuJoCo's physics-only rate for the vehicle of a URDF standing on a flat plane, as the baseline
of `wlv bench --mujoco` (the flat-ground reference, measured in the same run).

    python3 mujoco_flat.py VEHICLE.urdf [STEPS] [REPEAT] [FRONT_HIP FRONT_KNEE REAR_HIP REAR_KNEE]

Loads the URDF that `wlv urdf` writes (14 bodies with the world once the fixed hip frames are
fused, its floating base a free joint: 18 degrees of freedom), adds a ground plane and a position servo on each hip and knee holding the
standing posture (degrees; default the thesis's 150/-120 front and 30/120 rear), a 1 ms step,
MuJoCo's defaults otherwise (Euler,
Newton solver, pyramidal friction cones). Times STEPS steps of `mj_step` (no Python per step),
REPEAT times after a settling second, and prints one JSON line: the best steps/s, MuJoCo's
version, the body and degree-of-freedom counts and the mean number of contacts.
Needs `pip install mujoco`."""
import json
import math
import sys
import time

import mujoco

LEGS = ("fl", "fr", "rl", "rr")
# the thesis's default posture (Table 3-2, 3-3), degrees: front legs elbow, rear legs knee
POSTURE = {"fl": (150.0, -120.0), "fr": (150.0, -120.0), "rl": (30.0, 120.0), "rr": (30.0, 120.0)}


def build(urdf):
    spec = mujoco.MjSpec.from_file(urdf)
    spec.option.timestep = 0.001
    base = spec.body("base_link")
    # `wlv urdf` gives the body a floating joint (a free joint here); an older URDF does not
    if not any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in base.joints):
        base.add_freejoint()
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[100.0, 100.0, 0.1])
    kp, kd = 3000.0, 60.0
    for leg in LEGS:
        for joint in ("hip", "knee"):
            spec.add_actuator(
                name=f"{leg}_{joint}_servo",
                target=f"{leg}_{joint}",
                trntype=mujoco.mjtTrn.mjTRN_JOINT,
                gaintype=mujoco.mjtGain.mjGAIN_FIXED,
                biastype=mujoco.mjtBias.mjBIAS_AFFINE,
                gainprm=[kp] + [0.0] * 9,
                biasprm=[0.0, -kp, -kd] + [0.0] * 7,
            )
    return spec.compile()


def stand(model, data):
    """The posture, the base at the height where the wheels just touch the plane."""
    mujoco.mj_resetData(model, data)
    for i, leg in enumerate(LEGS):
        for j, joint in enumerate(("hip", "knee")):
            q = math.radians(POSTURE[leg][j])
            data.qpos[model.joint(f"{leg}_{joint}").qposadr[0]] = q
            data.ctrl[2 * i + j] = q
    data.qpos[2] = 1.0
    mujoco.mj_kinematics(model, data)
    lowest = min(data.xpos[model.body(f"{leg}_wheel").id][2] for leg in LEGS)
    wheel = model.body("fl_wheel").id
    radius = max(model.geom_size[g][0] for g in range(model.ngeom) if model.geom_bodyid[g] == wheel)
    data.qpos[2] = 1.0 - (lowest - radius) + 0.001


def main():
    urdf = sys.argv[1]
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 20000
    repeat = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    if len(sys.argv) > 7:
        fh, fk, rh, rk = (float(a) for a in sys.argv[4:8])
        POSTURE.update({"fl": (fh, fk), "fr": (fh, fk), "rl": (rh, rk), "rr": (rh, rk)})
    model = build(urdf)
    data = mujoco.MjData(model)
    stand(model, data)
    mujoco.mj_step(model, data, nstep=1000)
    height = float(data.qpos[2])
    best = 0.0
    contacts = 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        mujoco.mj_step(model, data, nstep=steps)
        best = max(best, steps / (time.perf_counter() - t0))
        contacts = data.ncon
    print(json.dumps({
        "mujoco_version": mujoco.__version__,
        "steps_per_s": best,
        "bodies": int(model.nbody - 1),
        "dofs": int(model.nv),
        "contacts": int(contacts),
        "base_height_m": height,
        "final_base_height_m": float(data.qpos[2]),
    }))


if __name__ == "__main__":
    main()
