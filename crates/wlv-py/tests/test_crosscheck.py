"""wlv.Robot and wlv.crosscheck: the robot's software driving another plant, and MuJoCo's model
of the same vehicle on the same ground (tools/crosscheck.py writes the whole comparison)."""

import math
import os

import numpy as np
import pytest

import wlv

if os.environ.get("WLV_REQUIRE_MUJOCO") == "1":
    import mujoco  # CI installs it: a missing MuJoCo fails here rather than skips
else:
    mujoco = pytest.importorskip("mujoco")

from wlv import crosscheck  # noqa: E402

G = 9.80665


def test_robot_refuses_a_reading_that_is_not_finite():
    robot = wlv.Robot(wlv.load("terrain-2"), "attitude")
    angles = [math.radians(a) for a in (150, -120, 0) * 2 + (30, 120, 0) * 2]
    robot.step([0, 0, 0], [0, 0, 0], [0, 0, G], [0, 0, 0], angles, [0.0] * 12)
    speeds = [0.0] * 12
    speeds[4] = float("nan")
    with pytest.raises(wlv.SimulationError) as e:
        robot.step([0, 0, 0], [0, 0, 0], [0, 0, G], [0, 0, 0], angles, speeds)
    assert "legs[1].knee_rad_s" in str(e.value)


def test_robot_motor_torques_follow_the_motors_limits():
    s = wlv.load("terrain-2")
    robot = wlv.Robot(s)
    from wlv.crosscheck import tomllib

    plant = tomllib.loads(s.config_toml())["plant"]
    out = robot.motor_torques([1000.0] * 12, [0.0] * 12)
    assert out[0] == plant["joint_motor"]["peak_torque_nm"]
    assert out[2] == plant["wheel_motor"]["peak_torque_nm"]
    # at the no-load speed a motor gives nothing more in its direction of motion
    no_load = plant["joint_motor"]["no_load_speed_rad_s"]
    out = robot.motor_torques([100.0] * 12, [no_load] * 12)
    assert abs(out[1]) < 1e-9


def test_the_definitions_are_summary_json_s():
    """crosscheck.metrics on wlv's own series gives wlv's own metrics: both engines are judged
    by one definition."""
    r = wlv.run("terrain-2", set={"duration_s": 4.0}, variant="attitude")
    m = crosscheck.metrics(r["series"], r["metrics"]["window_from_s"], r["metrics"]["window_to_s"])
    for key in ("max_abs_pitch_deg", "max_abs_roll_deg", "peak_hip_torque_nm",
                "p999_knee_torque_nm", "p999_wheel_torque_nm", "mean_height_m"):
        assert m[key] == pytest.approx(r["metrics"][key], rel=1e-9, abs=1e-12), key


def test_the_model_is_the_vehicle_at_wlvs_start():
    s = wlv.load("terrain-2", variant="attitude")
    m = crosscheck.build(s, "attitude", contact="mujoco")
    from wlv.crosscheck import tomllib

    plant = tomllib.loads(s.config_toml("attitude"))["plant"]
    total = plant["body_mass_kg"] + 4 * (
        plant["thigh_mass_kg"] + plant["calf_mass_kg"] + plant["wheel_mass_kg"])
    assert m.model.body_mass.sum() == pytest.approx(total, rel=1e-12)
    data = mujoco.MjData(m.model)
    crosscheck._start(m, data, wlv.Simulation(s, "attitude").sample())
    r = plant["geometry"]["wheel_radius_m"]
    for leg in crosscheck.LEGS:
        z = data.xpos[m.model.body(f"{leg}_wheel").id][2]
        # wlv drops the vehicle from 0.5 mm (drop_height_m) above the flat ground's z = 0
        assert z - r == pytest.approx(0.0005, abs=1e-6), leg


def test_the_height_field_is_wlvs_ground():
    """Rays cast down onto MuJoCo's height field hit wlv's exact ground heights, across the
    tracks too (terrain 3's left wave leads the right by half a period)."""
    s = wlv.load("terrain-3", variant="attitude")
    m = crosscheck.build(s, "attitude", contact="mujoco", x_range_m=(-0.5, 3.0))
    data = mujoco.MjData(m.model)
    mujoco.mj_forward(m.model, data)
    rng = np.random.default_rng(7)
    x = rng.uniform(0.5, 2.5, 40)
    y = rng.uniform(-0.35, 0.35, 40)
    want = s.ground_height(x, y, "attitude")
    assert np.ptp(want) > 0.05  # the points span the waves
    geom = np.zeros(1, dtype=np.int32)
    for xi, yi, h in zip(x, y, want):
        dist = mujoco.mj_ray(m.model, data, [xi, yi, 1.0], [0, 0, -1.0], None, 1, -1, geom)
        # linear between 5 x 10 mm samples: the wave's chord sags below it by 0.03 mm
        assert 1.0 - dist == pytest.approx(h, abs=1e-4), (xi, yi)


def test_standing_wheel_loads_and_torques_agree():
    """Standing still (the step test before its step at 1 s): MuJoCo's wheels carry the
    vehicle's weight, and its knees the torque wlv's do. The hips are left out: a four-wheeled
    stance is statically indeterminate along x, and the share of the horizontal forces is the
    contact model's (docs/validation/crosscheck.md)."""
    s = wlv.load("step-test", set={"duration_s": 0.9, "metrics.from_s": 0.0,
                                   "plant.wheel.model": "ball"}, variant="attitude")
    ms = crosscheck.simulate(s, "attitude", wheel="sphere", contact="mujoco")
    ws = s.run("attitude")["series"]
    late_m, late_w = ms["t_s"] >= 0.5, ws["t_s"] >= 0.5
    total = 72.4 * G
    assert ms["contact_force_n"][late_m][:, :, 2].sum(axis=1).mean() == pytest.approx(total, rel=0.01)
    knees_m = ms["torque_nm"][late_m][:, 1::3].mean(axis=0)
    knees_w = ws["torque_nm"][late_w][:, 1::3].mean(axis=0)
    np.testing.assert_allclose(knees_m, knees_w, rtol=0.05)
    assert ms["z_m"][late_m].mean() == pytest.approx(ws["z_m"][late_w].mean(), abs=1e-3)


def test_matched_contact_is_wlvs_stiffness():
    s = wlv.load("step-test", set={"duration_s": 0.5, "metrics.from_s": 0.0}, variant="attitude")
    contact = crosscheck.matched_contact(s, "attitude", wheel="sphere")
    ms = crosscheck.simulate(s, "attitude", wheel="sphere", contact=contact)
    late = ms["t_s"] >= 0.2
    k = ms["contact_force_n"][late][:, :, 2].mean() / ms["penetration_m"][late].mean()
    # matched within 3 % over 0.1-0.3 s; still settling a little after
    assert k == pytest.approx(crosscheck.WLV_CONTACT_STIFFNESS_N_M, rel=0.05)
    # and MuJoCo's default is softer: the match did something
    default = crosscheck.simulate(s, "attitude", wheel="sphere", contact="mujoco")
    k0 = default["contact_force_n"][late][:, :, 2].mean() / default["penetration_m"][late].mean()
    assert k0 < 0.7 * k


def test_terrain_2_pitch_agrees():
    """The thesis's terrain 2 under its attitude loop, the waves moved closer to the start:
    MuJoCo's largest pitch is wlv's within 10 % (the full report's runs agree within 2 %)."""
    s = wlv.load("terrain-2", set={"duration_s": 6.0, "terrain.start_x_m": 0.45,
                                   "plant.wheel.model": "ball"}, variant="attitude")
    r = crosscheck.run(s, "attitude", wheel="sphere")
    assert r["wlv"]["max_abs_pitch_deg"] > 0.3  # the waves were reached
    assert r["mujoco"]["max_abs_pitch_deg"] == pytest.approx(
        r["wlv"]["max_abs_pitch_deg"], rel=0.10)
    assert r["mujoco"]["p999_knee_torque_nm"] == pytest.approx(
        r["wlv"]["p999_knee_torque_nm"], rel=0.30)


def test_no_integrator_chatter_under_the_tuned_gains():
    """Standing under terrain 3's tuned loops, MuJoCo's knee torques are as steady as wlv's.
    With MuJoCo's Euler they chatter: at 1 ms over the motors' whole range (about 300 N m), at
    0.25 ms over 150-170 N m; the reason the cross-check runs MuJoCo's RK4."""
    s = wlv.load("terrain-3", set={"duration_s": 1.5}, variant="attitude-tuned")
    ms = crosscheck.simulate(s, "attitude-tuned", wheel="sphere", contact="mujoco",
                             x_range_m=(-1.0, 1.5))
    ws = s.run("attitude-tuned")["series"]
    knee_m = ms["torque_nm"][ms["t_s"] >= 0.5][:, 1]
    knee_w = ws["torque_nm"][ws["t_s"] >= 0.5][:, 1]
    assert np.ptp(knee_w) < 3.0
    assert np.ptp(knee_m) < 10.0


def test_build_matches_the_contact_by_default_and_run_refuses_a_lost_set():
    s = wlv.load("step-test", set={"duration_s": 0.5, "metrics.from_s": 0.0}, variant="attitude")
    m = crosscheck.build(s, "attitude", wheel="sphere")
    tc = m.model.geom_solref[m.wheel_geoms[0]][0]
    assert tc != crosscheck.MUJOCO_SOLREF[0]  # matched, not MuJoCo's default
    with pytest.raises(TypeError):
        crosscheck.run(s, "attitude", set={"duration_s": 0.2})


def test_the_wheels_push_against_rolling_resistance():
    """Driving on flat ground, the wheel motors' mean torque with rolling resistance less the
    same run's without it is c N r a wheel (the run still settles from its speed ramp, which
    the difference takes out)."""
    base = {"duration_s": 0.9, "metrics.from_s": 0.0,
            "setpoint.wheel_speed_deg_s": [[0.0, 0.0], [0.2, 100.0]]}
    means = []
    for c in (0.015, 0.0):
        s = wlv.load("step-test", set={**base, "plant.wheel.rolling_resistance": c},
                     variant="attitude")
        ms = crosscheck.simulate(s, "attitude", wheel="sphere", contact="mujoco")
        means.append(ms["torque_nm"][ms["t_s"] >= 0.6][:, 2::3].mean())
    c_n_r = 0.015 * 177.5 * 0.1 * math.tanh(math.radians(100.0) / 0.5)
    assert means[0] - means[1] == pytest.approx(c_n_r, rel=0.05), means
