"""Binding-drift checks, not physics: the Python results equal the CLI's JSON for the same
inputs, bit for bit. Both front ends call the same library functions (geometry, stiffness, wear,
one simulate case, a small ensemble on the CPU and on a GPU, which in CI is Mesa's lavapipe
selected by WGPU_BACKEND=vulkan), so a failure here means one binding passes its arguments or
converts its results differently from the other; it says nothing about whether the numbers are
right. The physics is tested in the core crate's `tests/` against independent sources."""

import csv
import math
import os

import numpy as np
import pytest

import gearwear


def test_geometry_equals_cli(cli):
    assert gearwear.geometry() == cli("geometry", "--json")


def test_stiffness_equals_cli(cli):
    want = cli("stiffness", "--wear-cycles", "2e6", "--harmonics", "12", "--json")
    got = gearwear.stiffness(wear_cycles=2e6, harmonics=12)
    samples = want.pop("samples")
    np.testing.assert_array_equal(got["phase"], [s["phase"] for s in samples])
    np.testing.assert_array_equal(got["k_n_per_m"], [s["k_n_per_m"] for s in samples])
    np.testing.assert_array_equal(got["pairs"], [s["pairs"] for s in samples])
    f_want, f_got = want.pop("fourier"), got["fourier"]
    for k in ("cos", "sin"):
        np.testing.assert_array_equal(f_got[k], f_want.pop(k))
    assert {k: f_got[k] for k in f_want} == f_want
    assert {k: got[k] for k in want} == want


def test_wear_history_equals_cli(cli):
    want = cli("wear", "--cycles", "2e6", "--steps", "20", "--json")
    got = gearwear.wear(cycles=2e6, steps=20)
    hist = want["stiffness_reduction_history"]
    np.testing.assert_array_equal(got["history_cycles"], [r["cycles"] for r in hist])
    np.testing.assert_array_equal(got["history_reduction_percent"], [r["percent"] for r in hist])
    assert got["wear_coefficient_m2_per_n"] == want["wear_coefficient_m2_per_n"]
    # The CLI decimates each profile to about 200 points; its maxima are the full profile's.
    final = got["snapshots"][-1]
    prof = [p for p in want["profiles"] if p["cycles"] == 2e6][0]
    assert final["driving"]["depth_um"].max() == prof["driving_max_um"]
    assert final["driven"]["depth_um"].max() == prof["driven_max_um"]


def test_adaptive_wear_equals_cli(cli):
    # The default of both: the adaptive step (--wear-tol 0.01), the same profile updates.
    want = cli("wear", "--cycles", "2e6", "--json")
    got = gearwear.wear(cycles=2e6)
    hist = want["stiffness_reduction_history"]
    np.testing.assert_array_equal(got["history_cycles"], [r["cycles"] for r in hist])
    np.testing.assert_array_equal(got["history_reduction_percent"], [r["percent"] for r in hist])
    assert got["steps"] == want["steps"] == want["control"]["stats"]["accepted"]
    assert got["verdict"] == want["control"]["verdict"]
    final = got["snapshots"][-1]
    prof = [p for p in want["profiles"] if p["cycles"] == 2e6][0]
    assert final["driving"]["depth_um"].max() == prof["driving_max_um"]


DUTY = """
[duty_cycle]
mode = "mixed"
[[duty_cycle.bin]]
torque_nm = 30.0
driven_speed_rpm = 900.0
share = 0.7
[[duty_cycle.bin]]
torque_nm = 80.0
driven_speed_rpm = 300.0
share = 0.3
"""


def test_duty_cycle_wear_equals_cli(cli, tmp_path):
    # A two-bin spectrum: the same run from Python as from `gearwear --config FILE wear`.
    f = tmp_path / "duty.toml"
    f.write_text(DUTY)
    want = cli("--config", str(f), "wear", "--cycles", "1e6", "--json")
    got = gearwear.wear(gearwear.Config(DUTY), cycles=1e6)
    hist = want["stiffness_reduction_history"]
    np.testing.assert_array_equal(got["history_reduction_percent"], [r["percent"] for r in hist])
    assert got["duty_cycle_bins"] == want["duty_cycle"]["bins"]
    assert [b["share"] for b in got["duty_cycle_bins"]] == [0.7, 0.3]
    final = got["snapshots"][-1]
    prof = [p for p in want["profiles"] if p["cycles"] == 1e6][0]
    assert final["driven"]["depth_um"].max() == prof["driven_max_um"]
    with pytest.raises(ValueError, match="`steps`"):
        gearwear.wear(gearwear.Config(DUTY), cycles=1e6, steps=5)


DUTY_DYNAMIC = """
[stiffness]
samples_per_period = 64
[duty_cycle]
mode = "mixed"
[[duty_cycle.bin]]
torque_nm = 50.0
driven_speed_rpm = 600.0
share = 0.7
[[duty_cycle.bin]]
torque_nm = 100.0
driven_speed_rpm = 600.0
share = 0.3
"""


def test_duty_cycle_dynamic_wear_equals_cli(cli, tmp_path):
    # The 70 / 30 spectrum of issue 22 at a coarse tolerance over 2e4 cycles: the same run
    # from Python as from `gearwear --config FILE wear --dynamic`.
    f = tmp_path / "duty.toml"
    f.write_text(DUTY_DYNAMIC)
    flags = ["--steps-per-period", "64", "--periods", "120", "--transient", "80"]
    flags += ["--series-periods", "20", "--wear-tol", "0.05", "--regime-resolution", "0.2"]
    want = cli("--config", str(f), "wear", "--dynamic", "--cycles", "2e4", *flags, "--json")
    got = gearwear.wear_dynamic_duty(
        gearwear.Config(DUTY_DYNAMIC),
        cycles=2e4,
        steps_per_period=64,
        periods=120,
        transient=80,
        series_periods=20,
        wear_tol=0.05,
        regime_resolution=0.2,
    )
    assert got == want
    assert [b["share"] for b in got["bins"]] == [0.7, 0.3]


def test_runup_equals_cli(cli):
    # A short ramp both ways with its step check, no stationary sweep.
    flags = ["--from-rpm", "480", "--to-rpm", "612", "--over-periods", "100"]
    want = cli("runup", *flags, "--stationary", "0", "--check-convergence", "--json")
    got = gearwear.runup(
        from_rpm=480, to_rpm=612, over_periods=100, stationary=0, check_convergence=True
    )
    for ramp in got["ramps"]:
        w = ramp.pop("per_window")
        assert w["omega"].dtype == np.float64 and len(w["omega"]) == ramp["windows"]
        np.testing.assert_array_equal(w["peak_to_peak"], w["x_max"] - w["x_min"])
        assert "convergence" in ramp
    assert got == want


def test_simulate_equals_cli(cli):
    args = dict(load=0.08, wear_cycles=1e7, periods=600, transient=300)
    want = cli(
        "simulate", "--load", "0.08", "--wear-cycles", "1e7", "--periods", "600",
        "--transient", "300", "--json",
    )
    got = gearwear.simulate(**args)
    np.testing.assert_array_equal(got["poincare"], np.array(want.pop("poincare")))
    np.testing.assert_array_equal(got["final_state"], np.array(want.pop("final_state")))
    assert {k: got[k] for k in want} == want
    assert got["label"] == "periodic-1"  # the study: periodic at heavy load, every wear state


def _ensemble_cli(cli, tmp_path, backend):
    out = tmp_path / f"cli-{backend}"
    summary = cli(
        "ensemble", "--sweep", "omega=0.8:1.6:6", "--sweep", "load=0.04:0.08:2",
        "--periods", "120", "--steps-per-period", "32", "--backend", backend,
        "--out", str(out), "--quiet", "--json",
    )
    with open(out / "trajectories.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return summary, rows


def _ensemble_py(backend):
    return gearwear.ensemble(
        sweep=["omega=0.8:1.6:6", "load=0.04:0.08:2"], periods=120, steps_per_period=32,
        backend=backend,
    )


def _same_ensemble(got, summary, rows):
    assert got["run_id"] == summary["run_id"]
    no_timing = lambda s: {k: v for k, v in s.items() if k != "timing"}  # noqa: E731
    assert no_timing(got["summary"]) == no_timing(summary)
    cols = got["columns"]
    assert list(cols) == list(rows[0])
    for name, col in cols.items():
        cells = [r[name] for r in rows]
        if col.dtype.kind == "U":
            assert col.tolist() == cells, name
        else:
            want = [float(c) if c != "" else math.nan for c in cells]
            np.testing.assert_array_equal(col.astype(np.float64), want, err_msg=name)


def test_ensemble_on_the_cpu_equals_cli(cli, tmp_path):
    summary, rows = _ensemble_cli(cli, tmp_path, "cpu")
    got = _ensemble_py("cpu")
    assert got["backend"] == "cpu" and got["out"] is None
    _same_ensemble(got, summary, rows)


def test_ensemble_on_a_gpu_equals_cli(cli, tmp_path):
    # On CI machines the GPU is lavapipe (WGPU_BACKEND=vulkan); no adapter fails, never skips.
    assert os.environ.get("WGPU_BACKEND"), "set WGPU_BACKEND (vulkan for lavapipe)"
    summary, rows = _ensemble_cli(cli, tmp_path, "gpu")
    got = _ensemble_py("gpu")
    assert got["backend"] == "gpu"
    _same_ensemble(got, summary, rows)
    assert got["summary"]["precision"] == "f32"


def test_ensemble_out_directory_is_the_cli_layout(tmp_path):
    got = gearwear.ensemble(sweep=["omega=0.9:1.1:3"], periods=60, backend="cpu", out=tmp_path / "e")
    assert got["out"] == str(tmp_path / "e")
    assert (tmp_path / "e" / "summary.json").exists()
    assert (tmp_path / "e" / "trajectories.csv").exists()
    with pytest.raises(ValueError, match="trajectories"):
        gearwear.ensemble(sample=["omega=uniform:0.9:1.1"], periods=60, backend="cpu")


def test_contact_equals_cli(cli):
    want = cli("contact", "--wear-cycles", "2e6", "--samples", "64", "--json")
    got = gearwear.contact(wear_cycles=2e6, samples=64)
    for k in ("ste_um", "kinematic_te_um", "ste_urad", "effective_stiffness_n_per_m",
              "ste_harmonics_um", "loaded_pairs"):
        np.testing.assert_array_equal(got[k], np.array(want.pop(k)), err_msg=k)
    for k in ("pair_load_n", "pair_share"):  # rows padded with 0 to the most pairs in contact
        rows = want.pop(k)
        width = max(len(r) for r in rows)
        assert got[k].shape == (64, width)
        np.testing.assert_array_equal(got[k], [r + [0.0] * (width - len(r)) for r in rows])
    assert got["ste_um"].shape == (64,) and got["pair_load_n"].shape[0] == 64
    cp = want.pop("contact_pressure")
    for k, col in got["contact_pressure"].items():
        np.testing.assert_array_equal(col, [p[k] for p in cp], err_msg=k)
    assert {k: got[k] for k in want} == want
