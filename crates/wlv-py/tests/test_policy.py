"""A policy file as wlv reads and runs it: the network, a scenario's `[policy]`, errors."""

import json

import numpy as np
import pytest

import wlv


def _write_policy(path, widths, params, activation="tanh", action="leg-torques", every=10):
    path.write_text(
        json.dumps(
            {
                "format": "wlv-policy",
                "version": 1,
                "action": action,
                "every": every,
                "activation": activation,
                "widths": widths,
                "params": [float(p) for p in params],
            }
        )
    )
    return path


def _numpy_forward(widths, params, activation, x):
    """The same network in numpy (float64): per layer, weights out x in row-major, then biases."""
    act = np.tanh if activation == "tanh" else (lambda v: np.maximum(v, 0.0))
    y = x.astype(np.float64)
    offset = 0
    layers = list(zip(widths[:-1], widths[1:]))
    for i, (n_in, n_out) in enumerate(layers):
        w = np.asarray(params[offset : offset + n_in * n_out]).reshape(n_out, n_in)
        offset += n_in * n_out
        b = np.asarray(params[offset : offset + n_out])
        offset += n_out
        y = y @ w.T + b
        if i + 1 < len(layers):
            y = act(y)
    return y


@pytest.mark.parametrize("activation", ["tanh", "relu"])
def test_the_network_is_the_one_in_the_file(tmp_path, activation):
    rng = np.random.default_rng(7)
    widths = [39, 16, 16, 8]
    count = sum(i * o + o for i, o in zip(widths[:-1], widths[1:]))
    params = rng.normal(0.0, 0.3, count).astype(np.float32)
    p = wlv.Policy.load(_write_policy(tmp_path / "p.json", widths, params, activation))
    assert (p.inputs, p.outputs, p.every, p.action) == (39, 8, 10, "leg-torques")
    x = rng.normal(0.0, 1.0, (32, 39)).astype(np.float32)
    got = p.forward(x)
    want = _numpy_forward(widths, params.astype(np.float64), activation, x)
    assert got.shape == (32, 8)
    # f32 arithmetic over 39 + 16 + 16 terms of order one: 1e-5 is a few ulps of the sums
    np.testing.assert_allclose(got, want, atol=1e-5)
    with pytest.raises(ValueError, match="40 columns"):
        p.forward(np.zeros((1, 40), np.float32))


def test_a_zero_policy_leaves_the_controller_alone(tmp_path):
    widths = [39, 8, 8]
    zero = _write_policy(tmp_path / "zero.json", widths, np.zeros(39 * 8 + 8 + 8 * 8 + 8))
    over = {"duration_s": 1.5}
    base = wlv.run("learn-level", set=over, variant="skyhook-robust")
    with_zero = wlv.run("learn-level", set={**over, "policy.file": str(zero)}, variant="skyhook-robust")
    np.testing.assert_array_equal(base["series"]["pitch_deg"], with_zero["series"]["pitch_deg"])
    # and one that acts changes the run
    acting = _write_policy(tmp_path / "acting.json", widths, np.full(39 * 8 + 8 + 8 * 8 + 8, 0.05))
    moved = wlv.run("learn-level", set={**over, "policy.file": str(acting)}, variant="skyhook-robust")
    assert not np.array_equal(base["series"]["pitch_deg"], moved["series"]["pitch_deg"])


def test_bad_policy_files_are_scenario_errors(tmp_path):
    with pytest.raises(wlv.ScenarioError, match="policy.file") as e:
        wlv.load("learn-level", set={"policy.file": str(tmp_path / "missing.json")})
    assert "missing.json" in str(e.value)
    wrong = _write_policy(tmp_path / "wrong.json", [12, 8], np.zeros(12 * 8 + 8))
    with pytest.raises(wlv.ScenarioError, match="input 39 and output 8"):
        wlv.load("learn-level", set={"policy.file": str(wrong)})
    (tmp_path / "text.json").write_text('{"format": "other"}')
    with pytest.raises(wlv.ScenarioError, match="not a wlv policy file"):
        wlv.Policy.load(tmp_path / "text.json")


def test_the_bundled_policy_loads():
    sc = wlv.load("learn-level", variant="policy")
    r = sc.run("policy")
    assert r["outcome"] == "completed"
