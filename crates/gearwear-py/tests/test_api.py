"""The documented shapes and dtypes, arrays that are not copies, ValueError naming the field,
the GIL released during an ensemble, Ctrl-C and progress between batches, the classifier on a
user's own points, and the example script."""

import _thread
import ast
import os
import pathlib
import re
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import gearwear

REPO = pathlib.Path(__file__).resolve().parents[3]


def owned_by_rust(a: np.ndarray) -> bool:
    """A Rust Vec moved into numpy: the array does not own its data, its base is the Rust
    container (numpy's PySliceContainer), and it is C-contiguous and writeable."""
    return (
        not a.flags.owndata
        and type(a.base).__name__ == "PySliceContainer"
        and a.flags.c_contiguous
        and a.flags.writeable
    )


def test_stiffness_shapes_dtypes_and_no_copy():
    s = gearwear.stiffness(samples=256, harmonics=10)
    for k in ("phase", "k_n_per_m"):
        assert s[k].shape == (256,) and s[k].dtype == np.float64, k
        assert owned_by_rust(s[k]), k
    assert s["pairs"].shape == (256,) and s["pairs"].dtype == np.int64
    assert set(np.unique(s["pairs"])) <= {1, 2, 3}
    for k in ("cos", "sin"):
        assert s["fourier"][k].shape == (10,) and s["fourier"][k].dtype == np.float64
        assert owned_by_rust(s["fourier"][k])
    # The study's pair: a contact ratio of 2.23 means two or three pairs, never one.
    assert abs(s["contact_ratio"] - 2.233) < 1e-3
    assert abs(s["mean_n_per_m"] - s["k_n_per_m"].mean()) <= 1e-9 * s["mean_n_per_m"]


def test_simulate_shapes_dtypes_and_no_copy():
    sim = gearwear.simulate(load=0.08, periods=600, transient=300)
    assert sim["poincare"].shape == (300, 2) and sim["poincare"].dtype == np.float64
    # (n, 2) arrays are an ndarray moved into numpy: base is the Rust container too.
    assert type(sim["poincare"].base).__name__ == "PySliceContainer"
    assert not sim["poincare"].flags.owndata and sim["poincare"].flags.c_contiguous
    assert sim["final_state"].shape == (2,)
    n = len(sim["series_x"])
    assert n == 240 * 16  # the last 240 recorded periods at 16 samples per period
    assert sim["series_mesh_periods"].shape == (n,)
    np.testing.assert_allclose(np.diff(sim["series_mesh_periods"]), 1 / 16, rtol=0, atol=1e-12)
    assert sim["spectrum_frequency_ratio"].shape == sim["spectrum_amplitude"].shape
    for k in ("series_x", "series_mesh_periods", "spectrum_frequency_ratio", "spectrum_amplitude"):
        assert sim[k].dtype == np.float64 and owned_by_rust(sim[k]), k
    # Periodic-1: the last Poincaré points coincide, the spectrum's strongest line is w_h.
    assert sim["label"] == "periodic-1" and sim["period"] == 1
    assert np.ptp(sim["poincare"][-50:, 0]) < 1e-8
    assert abs(sim["dominant_frequency_ratio"] - 1.0) < 1e-3


def test_ensemble_columns_dtypes():
    e = gearwear.ensemble(sweep=["omega=0.8:1.2:5"], periods=80, backend="cpu")
    c = e["columns"]
    assert c["id"].dtype == np.int64 and c["id"].tolist() == [0, 1, 2, 3, 4]
    assert c["omega"].dtype == np.float64 and owned_by_rust(c["omega"])
    np.testing.assert_allclose(c["omega"], [0.8, 0.9, 1.0, 1.1, 1.2], rtol=0, atol=1e-15)
    assert c["class"].dtype.kind == "U" and c["class"].shape == (5,)
    assert e["summary"]["trajectories"] == 5


# A two-bin duty cycle, for the refusals of ``wear_dynamic_duty``.
DUTY_TOML = """
[duty_cycle]
[[duty_cycle.bin]]
torque_nm = 50.0
driven_speed_rpm = 600.0
share = 0.7
[[duty_cycle.bin]]
torque_nm = 100.0
driven_speed_rpm = 600.0
share = 0.3
"""


def _ramp(**kw):
    return gearwear.runup(from_rpm=480, to_rpm=612, over_periods=20, stationary=0, **kw)


def _duty(**kw):
    return gearwear.wear_dynamic_duty(gearwear.Config(DUTY_TOML), cycles=1e4, **kw)


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: gearwear.simulate(load=1e9), "`load`"),
        (lambda: gearwear.simulate(periods=10, transient=10), "`transient`"),
        (lambda: gearwear.simulate(steps_per_period=7), "`steps_per_period`"),
        (lambda: gearwear.simulate(damping=-1.0), "`damping`"),
        (lambda: gearwear.simulate(model="hydraulic"), "`model`"),
        (lambda: gearwear.stiffness(wear_cycles=-1.0), "`wear_cycles`"),
        (lambda: gearwear.stiffness(samples=8), "`samples`"),
        (lambda: gearwear.stiffness(harmonics=0), "`harmonics`"),
        (lambda: gearwear.wear(steps=0), "`steps`"),
        (lambda: gearwear.wear(wear_tol=0.0), "`wear_tol`"),
        (lambda: gearwear.wear(steps=5, wear_tol=0.01), "`wear_tol`"),
        (lambda: gearwear.wear_dynamic_duty(), "`config.duty_cycle`"),
        (lambda: _duty(wear_tol=0.0), "`wear_tol`"),
        (lambda: _duty(periods=10, transient=10), "`transient`"),
        (lambda: _duty(series_periods=0), "`series_periods`"),
        (lambda: _duty(steps_per_period=-1), "`steps_per_period`"),
        (lambda: gearwear.runup(from_rpm=480, to_rpm=480, over=1.0), "`to_rpm`"),
        (lambda: gearwear.runup(from_rpm=480, to_rpm=612), "`over`"),
        (lambda: gearwear.runup(direction="sideways"), "`direction`"),
        (lambda: _ramp(over=1.0), "`over_periods`"),
        (lambda: gearwear.runup(profile="speed.csv", from_rpm=480), "`from_rpm`"),
        (lambda: gearwear.runup(hop_periods=-1), "`hop_periods`"),
        (lambda: _ramp(table_oversample=0), "`table_oversample`"),
        (lambda: _ramp(window_periods=0), "`window_periods`"),
        (lambda: gearwear.ensemble(sweep=["omega=1:2"]), "`sweep`"),
        (lambda: gearwear.ensemble(sweep=["omega=1:2:3"], omega=1.0), "`omega`"),
        (lambda: gearwear.ensemble(backend="cuda"), "`backend`"),
        (lambda: gearwear.ensemble(precision="f16"), "`precision`"),
        (lambda: gearwear.Config(dynamics={"load": 1e9}), "`dynamics.load`"),
        (lambda: gearwear.Config("[gear.driving]\nteeth = 3\n"), "`gear.driving.teeth`"),
        (lambda: gearwear.classify([[0.0, 1.0, 2.0]]), "`points`"),
    ],
)
def test_bad_input_is_a_value_error_naming_the_field(call, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        call()


@pytest.mark.parametrize(
    "call, keyword",
    [
        (lambda: gearwear.runup(from_rpm=480, over=1.0), "profile=FILE"),
        (lambda: gearwear.runup(profile="speed.csv", from_rpm=480), "with profile"),
        (lambda: gearwear.runup(from_rpm=480, to_rpm=480, over=1.0), "other than from_rpm"),
        (lambda: _duty(wear_tol=0.0), "`wear_tol`"),
    ],
)
def test_messages_name_the_keywords_not_the_flags(call, keyword):
    """The allowed-value part too names the keyword argument, never a CLI flag."""
    with pytest.raises(ValueError) as e:
        call()
    assert keyword in str(e.value), str(e.value)
    assert "--" not in str(e.value), str(e.value)


def test_config_sources():
    assert "teeth" in gearwear.Config().to_toml()
    c = gearwear.Config(dynamics={"load": 0.08})
    assert c.to_dict()["dynamics"]["load"] == 0.08
    assert gearwear.Config("[dynamics]\nload = 0.08\n").to_dict() == c.to_dict()
    a = gearwear.simulate(c, periods=400, transient=200)
    b = gearwear.simulate(load=0.08, periods=400, transient=200)
    np.testing.assert_array_equal(a["poincare"], b["poincare"])
    with pytest.raises(ValueError, match="one source"):
        gearwear.Config("[dynamics]\n", dynamics={"load": 0.08})


def test_the_gil_is_released_during_an_ensemble():
    """A Python thread keeps running while an ensemble runs on another thread: it makes
    progress in the middle half of the ensemble call, where the GIL, were it held for the
    native work, would stop it completely."""
    done = threading.Event()
    span = {}

    def work():
        span["t0"] = time.perf_counter()
        span["e"] = gearwear.ensemble(
            sweep=["omega=0.5:2.5:2048"], periods=1000, steps_per_period=128, backend="cpu"
        )
        span["t1"] = time.perf_counter()
        done.set()

    t = threading.Thread(target=work)
    stamps = []
    t.start()
    n = 0
    while not done.is_set():
        n += 1
        if n % 1000 == 0:
            stamps.append(time.perf_counter())
    t.join()
    t0, t1 = span["t0"], span["t1"]
    assert t1 - t0 > 0.3, f"the ensemble took only {t1 - t0:.3f} s: too short to tell"
    lo, hi = t0 + 0.25 * (t1 - t0), t0 + 0.75 * (t1 - t0)
    during = sum(lo <= s <= hi for s in stamps)
    assert during >= 10, f"{during} thousand iterations in the middle half of a {t1 - t0:.2f} s run"
    assert span["e"]["summary"]["trajectories"] == 2048


def test_progress_is_called_after_each_batch():
    calls = []
    gearwear.ensemble(
        sweep=["omega=0.8:1.2:10"], periods=60, backend="cpu", batch_size=3,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert calls == [(1, 4), (2, 4), (3, 4), (4, 4)]


def test_an_exception_in_progress_stops_the_run_and_propagates(tmp_path):
    def stop(done, total):
        raise RuntimeError(f"stop at {done}/{total}")

    with pytest.raises(RuntimeError, match="stop at 1/4"):
        gearwear.ensemble(
            sweep=["omega=0.8:1.2:10"], periods=60, backend="cpu", batch_size=3,
            progress=stop, out=tmp_path / "run",
        )
    # The finished batch is checkpointed: the run resumes from there.
    e = gearwear.ensemble(
        sweep=["omega=0.8:1.2:10"], periods=60, backend="cpu", batch_size=3,
        out=tmp_path / "run", resume=True,
    )
    assert e["summary"]["trajectories"] == 10


def test_ctrl_c_interrupts_between_batches():
    # Ctrl-C is SIGINT with Python's own handler; a job started in the background (CI) may have
    # inherited SIGINT ignored, so the handler is installed as an interactive session has it.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        timer = threading.Timer(0.3, _thread.interrupt_main)  # what Ctrl-C does
        timer.start()
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            gearwear.ensemble(
                sweep=["omega=0.5:2.5:20000"], periods=400, backend="cpu", batch_size=256
            )
        timer.join()
        assert time.perf_counter() - t0 < 30
    finally:
        signal.signal(signal.SIGINT, previous)


def test_classify_users_points():
    # A period-2 orbit given as points: two alternating values.
    pts = np.array([[0.1, 0.2], [0.3, -0.1]] * 50)
    c = gearwear.classify(pts)
    assert c["class"] == "periodic" and c["period"] == 2 and c["label"] == "periodic-2"
    # The same as simulate's own verdict on its own points.
    sim = gearwear.simulate(load=0.08, periods=600, transient=300)
    c = gearwear.classify(
        sim["poincare"], series=sim["series_x"], samples_per_period=16,
        lyapunov_per_period=sim["lyapunov_per_period"], lyapunov_periods=300,
    )
    assert c["label"] == sim["label"]
    assert c["dominant_frequency_ratio"] == sim["dominant_frequency_ratio"]


def test_help_is_useful():
    """Every keyword argument of ``simulate`` (as the shipped type stub declares them) is
    explained in its docstring, by name: the claim is that ``help()`` documents each argument,
    checked against the stub, a source written apart from the docstring."""
    doc = gearwear.simulate.__doc__
    stub = ast.parse((pathlib.Path(gearwear.__file__).parent / "_gearwear.pyi").read_text())
    fn = next(n for n in stub.body if isinstance(n, ast.FunctionDef) and n.name == "simulate")
    names = [a.arg for a in fn.args.kwonlyargs]
    assert len(names) >= 15, names
    missing = [n for n in names if f"``{n}``" not in doc]
    assert not missing, f"simulate's docstring does not explain {missing}"
    assert "mesh frequency ratio" in doc and "rad" in doc and "poincare" in doc
    assert "(n, 2)" in doc
    assert "N/m" in gearwear.stiffness.__doc__
    assert (pathlib.Path(gearwear.__file__).parent / "py.typed").exists()
    assert (pathlib.Path(gearwear.__file__).parent / "_gearwear.pyi").exists()


def test_example_script_runs_headless(tmp_path):
    script = REPO / "examples" / "python" / "study_heavy_load.py"
    p = subprocess.run(
        [sys.executable, str(script), str(tmp_path)], capture_output=True, text=True,
        env={**os.environ, "MPLBACKEND": "Agg"}, check=False,
    )
    assert p.returncode == 0, p.stdout + p.stderr
    # The numbers it prints are the library's (the same calls made here) and the study's:
    # contact ratio 2.233 by hand (physics.md §1; the study rounds it to 2.23), and the 1.26 %
    # stiffness loss at 1e7 cycles that the default wear coefficient is calibrated to (Table 3).
    eps = re.search(r"contact ratio ([0-9.]+)", p.stdout).group(1)
    assert eps == f"{gearwear.geometry()['contact_ratio']:.3f}"
    assert abs(float(eps) - 2.233) <= 5e-4, eps
    red = re.search(r"reduction at 1e\+07 cycles: ([0-9.]+) %", p.stdout).group(1)
    assert red == f"{gearwear.stiffness(wear_cycles=1e7)['reduction_percent']:.3f}"
    assert abs(float(red) - 1.26) <= 2e-3, red
    # Both wear states periodic-1 (the study's heavy-load finding).
    assert len(re.findall(r": periodic-1 \(Lyapunov", p.stdout)) == 2, p.stdout
    # The figure is the one drawn: a PNG of 11 x 8 in at 90 dpi, 990 x 720 pixels (IHDR).
    png = (tmp_path / "heavy_load.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and png[12:16] == b"IHDR"
    assert (int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")) == (990, 720)
    assert len(png) > 10_000


def test_simulate_takes_the_stiffness_fourier_set(tmp_path):
    """The Fourier set of `stiffness()` (numpy arrays inside) is a stiffness for `simulate`, the
    same as the file `gearwear stiffness --out` writes."""
    import json

    f = gearwear.stiffness(harmonics=10)["fourier"]
    a = gearwear.simulate(stiffness=f, load=0.08, periods=400, transient=200)
    path = tmp_path / "fourier.json"
    path.write_text(json.dumps({k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in f.items()}))
    b = gearwear.simulate(stiffness=str(path), load=0.08, periods=400, transient=200)
    np.testing.assert_array_equal(a["poincare"], b["poincare"])
    assert a["label"] == b["label"]
    with pytest.raises(ValueError, match="`wear_cycles`"):
        gearwear.simulate(stiffness=f, wear_cycles=1e6)
