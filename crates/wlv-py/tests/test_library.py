"""The library as Python sees it: scenarios, runs, errors, simulations by hand, threads."""

import threading

import numpy as np
import pytest

import wlv


def test_bundled_scenarios_are_listed():
    names = wlv.scenarios()
    assert "terrain-2" in names and "learn-level" in names


def test_a_run_gives_metrics_series_and_files(tmp_path):
    r = wlv.run("terrain-2", set={"duration_s": 1.0}, variant="attitude", out_dir=tmp_path)
    assert r["outcome"] == "completed"
    # on flat ground before the waves the body stays level
    assert r["metrics"]["max_abs_pitch_deg"] < 0.5
    s = r["series"]
    n = len(s["t_s"])
    assert n > 50 and s["torque_nm"].shape == (n, 12)
    assert abs(s["t_s"][-1] - 1.0) < 0.02
    # the series is the run's: its largest |pitch| is the metric's (the window is the whole run)
    assert np.max(np.abs(s["pitch_deg"])) == pytest.approx(r["metrics"]["max_abs_pitch_deg"], rel=1e-9)
    assert r["mcap"] is not None and r["mcap"].endswith("attitude.mcap")
    assert (tmp_path / "attitude.csv").exists()


def test_overrides_change_the_run():
    slow = wlv.run("terrain-2", set={"duration_s": 0.5}, variant="attitude")
    assert slow["series"]["t_s"][-1] == pytest.approx(0.5, abs=0.02)


def test_errors_name_the_file_the_field_and_the_range():
    with pytest.raises(wlv.ScenarioError) as e:
        wlv.load("terrain-2", set={"duration_s": -1.0})
    msg = str(e.value)
    assert "duration_s" in msg and "allowed" in msg and "terrain-2" in msg
    with pytest.raises(wlv.ScenarioError, match="no variant `nope`"):
        wlv.load("terrain-2").run("nope")
    with pytest.raises(wlv.ScenarioError):
        wlv.load("/nonexistent/file.toml")
    # a ScenarioError is a ValueError
    assert issubclass(wlv.ScenarioError, ValueError)


def test_a_simulation_steps_by_hand():
    sim = wlv.Simulation(wlv.load("terrain-2", variant="attitude"))
    z0 = sim.sample()["position_m"][2]
    assert sim.step(200)
    s = sim.sample()
    assert s["t_s"] == pytest.approx(0.2)
    assert s["joint_torque_nm"].shape == (12,)
    assert s["contact_force_n"].shape == (4, 3)
    # standing: the four wheels carry the vehicle's weight (60 kg and more), the body holds
    assert 500 < s["contact_force_n"][:, 2].sum() < 900
    assert abs(s["position_m"][2] - z0) < 0.02
    assert "imu" in s["sensors"]


def test_runs_in_threads_release_the_gil():
    scenario = wlv.load("terrain-2", set={"duration_s": 0.3}, variant="attitude")
    out = [None, None]

    def go(i):
        out[i] = scenario.run()["metrics"]["max_abs_pitch_deg"]

    threads = [threading.Thread(target=go, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    # the same run twice: the same answer, whichever thread ran it
    assert out[0] is not None and out[0] == out[1]


def test_toml_values():
    assert wlv.toml_value(True) == "true"
    assert wlv.toml_value([[0.3, 0.0], [0.8, 100]]) == "[[0.3, 0.0], [0.8, 100]]"
    assert wlv.toml_value({"kp": 16.0}) == "{kp = 16.0}"
    assert wlv.toml_value("attitude") == '"attitude"'
