"""A Python loop of Controller.step over a logged input equals `tandem
replay` bit for bit; set_params and reset behave as the server's."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import tandem

DT = 0.002
# The replay log's columns and the step() signal each one is.
SIGNALS = {
    "v_x(m/s)": ("v", 0), "v_y(m/s)": ("v", 1), "omega_z(rad/s)": ("v", 2),
    "f_x(N)": ("u_h", 0), "f_y(N)": ("u_h", 1), "tau_z(Nm)": ("u_h", 2),
    "p_x(m)": ("pose", 0), "p_y(m)": ("pose", 1), "theta_z(rad)": ("pose", 2),
    "Power(Watt)": ("power_w", None), "d_factor": ("zeta", None),
    "f_1(N)": ("f", 0), "f_2(N)": ("f", 1), "f_3(N)": ("f", 2), "f_4(N)": ("f", 3),
    "f_m(N)": ("f_m", None), "-f_v": ("f_v", None), "W(J)": ("w", None),
    "dW_dfm": ("dw_dfm", None), "E(J)": ("energy_j", None), "dt(sec)": ("dt_s", None),
    "barrier_violated": ("barrier_violated", None),
}  # fmt: skip


def bits(x: np.ndarray) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).view(np.uint64)


@pytest.mark.parametrize(
    "spec,flags,params",
    [
        # the arc without the barrier: the object tears off, f_m goes low
        ({"scenario": "arc", "bap": False, "duration_s": 6}, ["--bap", "off"], {"bap": False}),
        # the translation at 50 Hz with other gains, the variable damping
        (
            {"scenario": "translate", "sensor_hz": 50, "duration_s": 4},
            ["--damping", "low"],
            {"damping_mode": "low", "k1": 15.0},
        ),
    ],
)
def test_a_python_loop_of_step_equals_tandem_replay(spec, flags, params, tandem_bin: Path, tmp_path: Path) -> None:
    # The input: a simulated run's log (its u_h and f on the 2 ms grid).
    recorded = tandem.sim(**spec).to_pandas()
    inp = tmp_path / "in.csv"
    recorded.to_csv(inp, index=False, float_format=None)
    args = [str(tandem_bin), "replay", "--input", str(inp), "--output", str(tmp_path / "out.csv"), *flags]
    if "k1" in params:
        (tmp_path / "p.json").write_text('{"k1": 15.0}')
        args += ["--params", str(tmp_path / "p.json")]
    subprocess.run(args, check=True, capture_output=True)
    replayed = tandem.read_log(tmp_path / "out.csv")

    # The same ticks in Python: each input row held for its own tick.
    u_h = recorded[["f_x(N)", "f_y(N)", "tau_z(Nm)"]].to_numpy()
    f = recorded[["f_1(N)", "f_2(N)", "f_3(N)", "f_4(N)"]].to_numpy()
    c = tandem.Controller(params)
    ticks = [c.step(u_h[k].tolist(), f[k].tolist(), DT) for k in range(len(recorded))]
    assert len(ticks) == len(replayed)
    for column, (signal, i) in SIGNALS.items():
        ours = [float(t[signal] if i is None else t[signal][i]) for t in ticks]
        assert np.array_equal(bits(ours), bits(replayed[column])), column
    # detached: the replay's latch of min f_i < f_min on the held sample
    latched = np.maximum.accumulate(f.min(axis=1) < c.params["f_min"]).astype(float)
    assert np.array_equal(latched, replayed["detached"].to_numpy())
    assert not any(t["input_rejected"] for t in ticks)


def test_step_returns_every_signal_of_the_tick() -> None:
    c = tandem.Controller()
    out = c.step([10.0, 0.0, 1.0], [-5.0, -4.0, -6.0, -5.0], DT)
    assert list(out) == [
        "v", "u_h", "u", "power_w", "zeta", "f", "f_m", "w", "dw_dfm", "f_v",
        "energy_j", "pose", "barrier_violated", "f_hat", "f_hat_m", "input_rejected",
        "dt_s",
    ]  # fmt: skip
    assert out["u_h"] == (10.0, 0.0, 1.0) and out["dt_s"] == DT
    assert out["v"][0] > 0 and c.state["v"] == list(out["v"])
    # numpy arrays are sequences too
    c.step(np.array([1.0, 2.0, 3.0]), np.zeros(4), DT)


def test_a_bad_input_is_refused_as_the_loop_refuses_it() -> None:
    c = tandem.Controller()
    c.step([10.0, 0.0, 0.0], [-5.0] * 4, DT)
    out = c.step([float("nan"), 0.0, 0.0], [-5.0] * 4, DT)
    assert out["input_rejected"] and out["v"] == (0.0, 0.0, 0.0) and out["u_h"][0] == 0.0
    assert c.step([1.0, 0.0, 0.0], [-5.0] * 4, 0.0)["input_rejected"]
    with pytest.raises(ValueError, match="u_h"):
        c.step([1.0, 2.0], [0.0] * 4, DT)


def test_set_params_keeps_the_state_and_reset_clears_it() -> None:
    c = tandem.Controller()
    for _ in range(10):
        c.step([10.0, 0.0, 0.0], [-5.0] * 4, DT)
    before = c.state
    c.set_params({"damping_mode": "high", "f0": 30})
    assert c.state == before and c.params["f0"] == 30.0 and c.params["damping_mode"] == "high"
    assert c.step([10.0, 0.0, 0.0], [-5.0] * 4, DT)["zeta"] == 1.0
    with pytest.raises(tandem.ValidationError) as e:
        c.set_params({"f0": 25, "k1": -1})
    assert e.value.field == "k1" and c.params["f0"] == 30.0, "all or nothing"
    c.reset()
    assert c.state == {"v": [0.0] * 3, "energy_j": 0.0, "pose": [0.0] * 3}
    assert c.params["f0"] == 30.0, "reset keeps the parameters"
