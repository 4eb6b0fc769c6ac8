"""The same vehicle, controller and terrain in MuJoCo: wlv's plant checked against an
independent engine.

The MuJoCo model is built from wlv's own URDF export of the scenario's vehicle
(:meth:`wlv.Scenario.urdf`), the ground from the scenario's terrain sampled as a height field
(:meth:`wlv.Scenario.ground_height`), and the robot is the scenario's own software
(:class:`wlv.Robot`: the controller, its sensor model, its set points), fed what ideal sensors
read in MuJoCo once a control period. What is matched, and what is not (see
docs/validation/crosscheck.md):

- matched: masses, inertias, lengths, joint axes and ranges (the URDF), the start (wlv's own
  initial state), gravity, the physics step, the motors' peak and torque-speed limits, the
  friction coefficient, the contact's static stiffness per wheel (``contact="matched"``:
  MuJoCo's contact time constant scaled until a standing wheel sinks as far under its load
  as in wlv, 1e6 N/m at wlv's default), rolling resistance (the same formula on MuJoCo's
  normal force, a torque from the ground on the wheel alone, as wlv applies it);
- not matched: the integrator (MuJoCo's RK4 at wlv's 1 ms step, as its first-order ones are
  not converged for this vehicle under the 1 kHz controller; wlv's rapier is semi-implicit
  Euler), the contact's damping (rapier's contact is inelastic; MuJoCo's is critically
  damped), the wheel's shape (``wheel="cylinder"``, the URDF's, against wlv's
  default ball-with-a-tread tyre; ``wheel="sphere"`` is wlv's contact shape), the solvers
  (MuJoCo's soft convex optimisation with a pyramidal friction cone against rapier's
  velocity-level impulses with position correction), the legs' link collisions (MuJoCo's
  boxes, wlv's capsules; neither touches the ground in these runs).

``wheel`` sets MuJoCo's wheel only: for the same shape in wlv, load the scenario with
``set={"plant.wheel.model": "ball"}`` beside ``wheel="sphere"`` (tools/crosscheck.py runs both
pairings). Needs ``pip install mujoco`` (the ``crosscheck`` extra).

    >>> from wlv import crosscheck
    >>> r = crosscheck.run("terrain-2", variant="attitude")
    >>> r["mujoco"]["max_abs_pitch_deg"], r["wlv"]["max_abs_pitch_deg"]
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10 (the `crosscheck` extra installs tomli there)
    import tomli as tomllib

from . import Robot, Scenario, Simulation, SimulationError, load

LEGS = ("fl", "fr", "rl", "rr")
JOINTS = ("hip", "knee", "wheel")
#: the height field's spacing, m: wlv meshes its sinewaves at 5 mm along x
HFIELD_DX_M = 0.005
#: across the tracks, m
HFIELD_DY_M = 0.01
#: how far the height field reaches beyond where wlv's run went, m
HFIELD_MARGIN_M = 1.0
#: a robot geom's contact type and affinity, and the ground's: robot parts meet the ground,
#: never each other (as in wlv, where the links collide with the ground only)
ROBOT_BITS, GROUND_BITS = 2, 1


@dataclass
class Model:
    """A MuJoCo model of a scenario's vehicle on its ground, with the indices a run needs."""

    model: Any
    base: int
    qpos: list[int]
    dofs: list[int]
    wheel_geoms: list[int]
    wheel_bodies: list[int]
    wheel_radius_m: float
    rolling_resistance: float
    ground: str


def _config(scenario: Scenario, variant: str | None) -> dict[str, Any]:
    return tomllib.loads(scenario.config_toml(variant))


#: wlv's static contact stiffness per wheel at the default 100 Hz, N/m (measured from the
#: penetration under each wheel's load: 1.00e6 at the 0.335 m stand height, see
#: ``plant.contact_natural_frequency_hz``); it scales with the frequency squared
WLV_CONTACT_STIFFNESS_N_M = 1.0e6
#: MuJoCo's default contact softness: a 20 ms time constant, critically damped
MUJOCO_SOLREF = (0.02, 1.0)


def wlv_contact_stiffness_n_m(plant: dict[str, Any]) -> float:
    """The static stiffness of one wheel's contact in wlv's plant, N/m."""
    return WLV_CONTACT_STIFFNESS_N_M * (plant["contact_natural_frequency_hz"] / 100.0) ** 2


def _solref(contact: Any) -> list[float]:
    """MuJoCo's ``solref`` for ``contact``: ``"mujoco"`` or a (time constant, damping ratio)."""
    if contact == "mujoco":
        return list(MUJOCO_SOLREF)
    if isinstance(contact, (tuple, list)) and len(contact) == 2:
        return [float(contact[0]), float(contact[1])]
    raise ValueError(
        f"contact must be 'matched', 'mujoco' or (time constant s, damping ratio), not {contact!r}"
    )


def build(
    scenario: Scenario | str,
    variant: str | None = None,
    *,
    wheel: str = "cylinder",
    contact: str = "matched",
    x_range_m: tuple[float, float] | None = None,
    y_half_width_m: float = 1.0,
    substeps: int = 1,
    noslip: int = 0,
) -> Model:
    """The MuJoCo model of ``scenario``'s vehicle (its variant ``variant``) on its ground.

    ``wheel``: ``"cylinder"`` (the URDF's wheel, the real shape) or ``"sphere"`` (a ball of
    the wheel's radius: wlv's contact shape). ``contact``: ``"matched"`` (wlv's contact
    stiffness) or ``"mujoco"`` (MuJoCo's default softness). A non-flat ground is
    a height field over ``x_range_m`` (default: the terrain's extent and a margin) and
    ``+-y_half_width_m``. ``noslip`` > 0 runs MuJoCo's no-slip solver for that many iterations
    after each step (sticking contacts then do not creep, as rapier's do not). ``contact`` may
    also be MuJoCo's ``solref`` pair itself (:func:`matched_contact` finds the pair for wlv's
    stiffness)."""
    import mujoco

    if isinstance(scenario, str):
        scenario = load(scenario, variant=variant)
    if contact == "matched":
        contact = matched_contact(scenario, variant, wheel=wheel, substeps=substeps)
    cfg = _config(scenario, variant)
    plant = cfg["plant"]
    if wheel not in ("cylinder", "sphere"):
        raise ValueError(f"wheel must be 'cylinder' or 'sphere', not {wheel!r}")
    spec = mujoco.MjSpec.from_string(scenario.urdf(variant))
    spec.option.timestep = cfg["physics_dt_s"] / substeps
    # RK4: MuJoCo's first-order integrators (Euler, implicitfast) are not converged here. At
    # wlv's 1 ms step the knees' torques chatter under the 1 kHz controller, and under
    # terrain 3's tuned gains they still do at 0.25 ms (a 170 N m range, standing); with RK4
    # they are steady at 1 ms and the same at 0.5 ms
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    spec.option.noslip_iterations = noslip
    spec.option.gravity = [0.0, 0.0, -9.80665]  # wlv's standard gravity
    base = spec.body("base_link")
    if not any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in base.joints):
        base.add_freejoint()
    radius = plant["geometry"]["wheel_radius_m"]
    solref = _solref(contact)
    friction = [plant["friction"], 0.0, 0.0]
    for g in spec.geoms:
        g.contype, g.conaffinity = ROBOT_BITS, GROUND_BITS
        g.friction = friction
        g.solref = solref
        if g.type == mujoco.mjtGeom.mjGEOM_CYLINDER and wheel == "sphere":
            g.type = mujoco.mjtGeom.mjGEOM_SPHERE
            g.size = [radius, 0.0, 0.0]
    ground = _add_ground(spec, scenario, variant, cfg, x_range_m, y_half_width_m)
    for g in spec.geoms:
        if g.name == "ground":
            g.contype, g.conaffinity = GROUND_BITS, ROBOT_BITS
            g.friction = friction
            g.solref = solref
    model = spec.compile()
    names = [f"{leg}_{joint}" for leg in LEGS for joint in JOINTS]
    wheels = [model.body(f"{leg}_wheel").id for leg in LEGS]
    wheel_geoms = []
    for b in wheels:
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b]
        wheel_geoms.append(geoms[0])
    return Model(
        model=model,
        base=model.body("base_link").id,
        qpos=[int(model.joint(n).qposadr[0]) for n in names],
        dofs=[int(model.joint(n).dofadr[0]) for n in names],
        wheel_geoms=wheel_geoms,
        wheel_bodies=wheels,
        wheel_radius_m=radius,
        rolling_resistance=plant["wheel"]["rolling_resistance"],
        ground=ground,
    )


def _add_ground(spec, scenario, variant, cfg, x_range_m, y_half_width_m) -> str:
    """A plane for flat ground, else a height field of the terrain's exact heights."""
    import mujoco

    terrain = cfg["terrain"]
    if terrain.get("kind", "flat") == "flat":
        spec.worldbody.add_geom(
            name="ground", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[100.0, 100.0, 0.1]
        )
        return "plane"
    if x_range_m is None:
        start = cfg.get("start_x_m", 0.0)
        x_range_m = (start - HFIELD_MARGIN_M, start + 12.0)
    x0, x1 = x_range_m
    nx = int(math.ceil((x1 - x0) / HFIELD_DX_M)) + 1
    ny = int(math.ceil(2.0 * y_half_width_m / HFIELD_DY_M)) + 1
    xs = np.linspace(x0, x1, nx)
    ys = np.linspace(-y_half_width_m, y_half_width_m, ny)
    gx, gy = np.meshgrid(xs, ys)  # rows along y, columns along x: MuJoCo's layout
    h = scenario.ground_height(gx.ravel(), gy.ravel(), variant).reshape(ny, nx)
    lo, hi = float(h.min()), float(h.max())
    span = max(hi - lo, 1e-6)
    spec.add_hfield(
        name="terrain",
        size=[(x1 - x0) / 2.0, y_half_width_m, span, 0.05],
        nrow=ny,
        ncol=nx,
        userdata=((h - lo) / span).ravel().tolist(),
    )
    spec.worldbody.add_geom(
        name="ground",
        type=mujoco.mjtGeom.mjGEOM_HFIELD,
        hfieldname="terrain",
        pos=[(x0 + x1) / 2.0, 0.0, lo],
    )
    return f"height field {nx} x {ny} ({HFIELD_DX_M * 1e3:.0f} x {HFIELD_DY_M * 1e3:.0f} mm)"


def _attitude(xmat: np.ndarray) -> list[float]:
    """Roll, pitch, yaw of ``world_from_body = Rz Ry Rx`` (wlv's convention)."""
    r = xmat.reshape(3, 3)
    pitch = math.asin(max(-1.0, min(1.0, -r[2, 0])))
    return [math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])]


def _wheel_forces(m: Model, data) -> tuple[np.ndarray, np.ndarray]:
    """Each wheel's contact force from the ground, world frame, N (4 x 3, summed over its
    contacts), and its normal load (4, N: the contacts' normal forces summed)."""
    import mujoco

    out = np.zeros((4, 3))
    normal = np.zeros(4)
    force = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        for k, g in enumerate(m.wheel_geoms):
            if c.geom1 == g or c.geom2 == g:
                mujoco.mj_contactForce(m.model, data, i, force)
                # the contact frame's rows are its normal and tangents; the force is on geom2
                # from geom1: the wheel's, from the ground, when the wheel is geom2
                f = c.frame.reshape(3, 3).T @ force[:3]
                out[k] += f if c.geom2 == g else -f
                normal[k] += force[0]
    return out, normal


def simulate(
    scenario: Scenario | str,
    variant: str | None = None,
    *,
    wheel: str = "cylinder",
    contact: str = "matched",
    duration_s: float | None = None,
    x_range_m: tuple[float, float] | None = None,
    substeps: int = 1,
    noslip: int = 0,
    stale_velocity: bool = False,
) -> dict[str, np.ndarray]:
    """Runs the scenario's robot on MuJoCo's plant; the series as ``wlv.run`` gives them
    (``t_s``, ``x_m``, ``y_m``, ``z_m``, ``roll_deg``, ``pitch_deg``, ``yaw_deg``,
    ``torque_nm`` (n, 12) applied, ``commanded_nm``) at the scenario's log rate, plus
    ``contact_force_n`` (n, 4, 3: each wheel's from the ground, world frame) and
    ``penetration_m`` (n, 4, the deepest per wheel), and the
    ``ground`` and MuJoCo's ``solref`` used. ``substeps`` MuJoCo steps make one of wlv's.
    ``stale_velocity`` gives the robot the body's velocity and angular velocity (and the
    accelerometer made from them) one physics step old, as wlv's plant reads them (its
    multibody's bodies get their velocities at the start of the next step).

    Raises SimulationError if MuJoCo's state stops being finite."""
    import mujoco

    if isinstance(scenario, str):
        scenario = load(scenario, variant=variant)
    cfg = _config(scenario, variant)
    if contact == "matched":
        contact = matched_contact(scenario, variant, wheel=wheel, substeps=substeps)
    m = build(
        scenario,
        variant,
        wheel=wheel,
        contact=contact,
        x_range_m=x_range_m,
        substeps=substeps,
        noslip=noslip,
    )
    model = m.model
    data = mujoco.MjData(model)
    robot = Robot(scenario, variant)
    _start(m, data, Simulation(scenario, variant).sample())
    dt = cfg["physics_dt_s"]
    every = max(1, round(cfg["control_dt_s"] / dt))
    log_every = max(1, round(1.0 / (cfg["log_rate_hz"] * dt)))
    steps = round((duration_s or cfg["duration_s"]) / dt)
    rows: dict[str, list] = {k: [] for k in _SERIES}
    asked = np.zeros(12)
    applied = np.zeros(12)
    v_prev = np.array(data.qvel[0:3])
    g = np.array([0.0, 0.0, -9.80665])
    forces = np.zeros((4, 3))
    # the body's velocity and angular velocity before the last step, and before that
    old_v, old_w, older_v = np.zeros(3), np.zeros(3), np.zeros(3)
    for n in range(steps + 1):
        if n % log_every == 0:
            _record(rows, m, data, n * dt, applied, asked, forces)
        if n == steps:
            break
        speeds = np.array([data.qvel[d] for d in m.dofs])
        if n % every == 0:
            rot = data.xmat[m.base].reshape(3, 3)
            if stale_velocity:
                v, w = old_v, old_w
                accel = rot.T @ ((v - older_v) / dt - g) if n > 1 else rot.T @ -g
            else:
                v, w = np.array(data.qvel[0:3]), np.array(data.qvel[3:6])
                accel = rot.T @ ((v - v_prev) / dt - g) if n > 0 else rot.T @ -g
            asked = robot.step(
                _attitude(data.xmat[m.base]),
                list(w),
                list(accel),
                list(v),
                [float(data.qpos[q]) for q in m.qpos],
                list(speeds),
            )
        forces, loads = _wheel_forces(m, data)
        applied = robot.motor_torques(list(asked), list(speeds))
        data.qfrc_applied[:] = 0.0
        for k, d in enumerate(m.dofs):
            data.qfrc_applied[d] = applied[k]
        data.xfrc_applied[:] = 0.0
        for leg, body in enumerate(m.wheel_bodies):
            # rolling resistance as wlv's plant has it: -c N r tanh(spin / 0.5 rad/s), a torque
            # from the ground on the wheel alone (not between wheel and calf), about its axle
            spin = speeds[3 * leg + 2]
            load = max(float(loads[leg]), 0.0)
            rr = -m.rolling_resistance * load * m.wheel_radius_m * math.tanh(spin / 0.5)
            axle = data.xmat[body].reshape(3, 3)[:, 1]
            data.xfrc_applied[body, 3:6] = rr * axle
        v_prev = np.array(data.qvel[0:3])
        older_v, old_v, old_w = old_v, v_prev, np.array(data.qvel[3:6])
        mujoco.mj_step(model, data, nstep=substeps)
        if not (np.all(np.isfinite(data.qpos)) and np.all(np.isfinite(data.qvel))):
            raise SimulationError(
                f"MuJoCo's state is no longer finite at t = {(n + 1) * dt:.3f} s "
                f"({scenario.name}, {variant or 'first variant'})"
            )
    out = {k: np.array(v) for k, v in rows.items()}
    out["ground"] = m.ground
    out["solref"] = tuple(_solref(contact))
    return out


_SERIES = (
    "t_s", "x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg",
    "torque_nm", "commanded_nm", "contact_force_n", "penetration_m",
)  # fmt: skip


def _record(rows, m: Model, data, t, applied, asked, forces) -> None:
    pos = data.xpos[m.base]
    roll, pitch, yaw = (math.degrees(a) for a in _attitude(data.xmat[m.base]))
    depth = [0.0] * 4
    for i in range(data.ncon):
        c = data.contact[i]
        for k, g in enumerate(m.wheel_geoms):
            if c.geom1 == g or c.geom2 == g:
                depth[k] = max(depth[k], -float(c.dist))
    for key, value in zip(
        _SERIES,
        (t, pos[0], pos[1], pos[2], roll, pitch, yaw, list(applied), list(asked), forces, depth),
    ):
        rows[key].append(value)


def matched_contact(
    scenario: Scenario, variant: str | None = None, *, wheel: str = "cylinder", substeps: int = 1
) -> tuple[float, float]:
    """MuJoCo's contact (time constant, damping ratio) whose static stiffness per wheel is
    wlv's, within 3 %: the scenario's first 0.3 s (standing, in every bundled case) run in
    MuJoCo, each wheel's load over its deepest penetration from 0.1 s on, and the time
    constant scaled by the square root of that stiffness over wlv's (MuJoCo's stiffness goes
    about as one over the time constant squared; its impedance also moves with the depth,
    hence a few rounds), no shorter than two MuJoCo steps. Critically damped: rapier's
    contact is inelastic, its damping ratio has no MuJoCo counterpart."""
    cfg = _config(scenario, variant)
    target = wlv_contact_stiffness_n_m(cfg["plant"])
    shortest = 2.0 * cfg["physics_dt_s"] / substeps
    contact: tuple[float, float] = MUJOCO_SOLREF
    for _ in range(6):
        stiffness = _static_stiffness(scenario, variant, wheel, contact, substeps)
        if abs(stiffness / target - 1.0) < 0.03:
            break
        tc = max(contact[0] * math.sqrt(stiffness / target), shortest)
        if tc == contact[0]:
            break  # as stiff as MuJoCo's step allows
        contact = (tc, 1.0)
    return contact


def _static_stiffness(scenario, variant, wheel, contact, substeps) -> float:
    """Each wheel's load over its penetration, standing, N/m (the mean of the four)."""
    probe = simulate(
        scenario, variant, wheel=wheel, contact=contact, duration_s=0.3, substeps=substeps
    )
    late = probe["t_s"] >= 0.1
    load = probe["contact_force_n"][late][:, :, 2].mean()
    depth = probe["penetration_m"][late].mean()
    if not (load > 0.0 and depth > 0.0):
        raise SimulationError(
            f"cannot match the contact: the wheels do not rest on the ground in the first 0.3 s "
            f"of {scenario.name} (mean load {load:.1f} N, penetration {depth * 1e3:.3f} mm)"
        )
    return float(load / depth)


def _start(m: Model, data, sample: dict[str, Any]) -> None:
    """wlv's initial state: the body's pose, the joints' angles, at rest."""
    import mujoco

    free = m.model.jnt_qposadr[m.model.body_jntadr[m.base]]
    data.qpos[free : free + 3] = sample["position_m"]
    x, y, z, w = sample["orientation_xyzw"]
    data.qpos[free + 3 : free + 7] = [w, x, y, z]
    for k, q in enumerate(m.qpos):
        data.qpos[q] = sample["joint_angle_rad"][k]
    data.qvel[:] = 0.0
    mujoco.mj_forward(m.model, data)


def metrics(series: dict[str, np.ndarray], from_s: float, to_s: float) -> dict[str, float]:
    """The compared figures over ``[from_s, to_s]``, with summary.json's definitions: the
    largest |pitch| and |roll| (deg), the body's mean height and its range (m), and per joint
    kind the largest |torque| and its 99.9th percentile over the four legs' samples (N m)."""
    t = series["t_s"]
    inside = (t >= from_s - 1e-9) & (t <= to_s + 1e-9)
    if not inside.any():
        raise ValueError(f"no sample in the window {from_s}..{to_s} s")
    z = series["z_m"][inside]
    out = {
        "max_abs_pitch_deg": float(np.abs(series["pitch_deg"][inside]).max()),
        "max_abs_roll_deg": float(np.abs(series["roll_deg"][inside]).max()),
        "mean_height_m": float(z.mean()),
        "height_range_m": float(z.max() - z.min()),
    }
    torques = np.abs(series["torque_nm"][inside])
    for j, kind in enumerate(JOINTS):
        values = torques[:, j::3].ravel()
        out[f"peak_{kind}_torque_nm"] = float(values.max())
        out[f"p999_{kind}_torque_nm"] = _percentile(values, 0.999)
    return out


def _percentile(values: np.ndarray, q: float) -> float:
    """The ``ceil(q n)``-th smallest value: summary.json's percentile (no interpolation)."""
    v = np.sort(values)
    rank = max(1, math.ceil(q * len(v)))
    return float(v[rank - 1])


def run(
    scenario: Scenario | str,
    variant: str | None = None,
    *,
    set: Any = None,
    wheel: str = "cylinder",
    contact: str = "matched",
    substeps: int = 1,
    noslip: int = 0,
    stale_velocity: bool = False,
) -> dict[str, Any]:
    """One case on both engines: wlv's run, then MuJoCo's over the same ground and time. A dict
    with ``wlv`` and ``mujoco`` (:func:`metrics` of each over wlv's metrics window), their
    ``series``, wlv's ``outcome`` and the ``window_s``. ``set`` (overrides, as
    :func:`wlv.load` takes them) applies to a scenario given by name or path; ``wheel`` is
    MuJoCo's (see the module's documentation for wlv's)."""
    if isinstance(scenario, str):
        scenario = load(scenario, set=set, variant=variant)
    elif set:
        raise TypeError(
            "set= applies to a scenario given by name or path; load this one with "
            "wlv.load(..., set=...) instead"
        )
    result = scenario.run(variant)
    ws = result["series"]
    window = (result["metrics"]["window_from_s"], result["metrics"]["window_to_s"])
    x_range = (float(ws["x_m"].min()) - HFIELD_MARGIN_M, float(ws["x_m"].max()) + HFIELD_MARGIN_M)
    duration = float(ws["t_s"][-1])
    ms = simulate(
        scenario,
        variant,
        wheel=wheel,
        contact=contact,
        duration_s=duration,
        x_range_m=x_range,
        substeps=substeps,
        noslip=noslip,
        stale_velocity=stale_velocity,
    )
    return {
        "outcome": result["outcome"],
        "window_s": window,
        "wlv": metrics(ws, *window),
        "mujoco": metrics(ms, *window),
        "wlv_metrics": result["metrics"],
        "series": {"wlv": ws, "mujoco": ms},
        "ground": ms["ground"],
    }
