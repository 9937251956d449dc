//! `gearwear._gearwear`: the Python binding of the gearwear library (pyo3 + the numpy crate).
//!
//! Every function here converts Python arguments, calls the library function the matching CLI
//! command calls, and converts the result: no physics here. Long calls release the GIL
//! (`Python::detach`); an ensemble checks for Ctrl-C and calls the progress callback after each
//! batch. Arrays are handed to numpy without copying: each is a Rust `Vec` moved into a numpy
//! array that owns it (`into_pyarray`). Bad input raises `ValueError` with the library's
//! message, which names the field (the keyword argument, or the config key such as
//! `dynamics.load`).

use gearwear::config::Config;
use gearwear::dynamics::{ModelKind, Precision};
use gearwear::ensemble::checkpoint::DirMode;
use gearwear::ensemble::options::EnsembleOptions;
use gearwear::ensemble::runner::{self, RunOptions};
use gearwear::ensemble::shard::Shard;
use gearwear::error::Error;
use gearwear::fourier::FourierSeries;
use gearwear::simulation::inputs::{SimulateInputs, StiffnessInput};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::PathBuf;
use std::sync::Mutex;

/// A library error as the Python exception a user expects: bad input (a value out of range, a
/// design that is not realisable, a file that does not parse) is `ValueError`, a failed read or
/// write `OSError`, the rest (GPU, numerical failures) `RuntimeError`; the message is the
/// library's, the same text the CLI prints after `error: `.
fn py_err(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::InvalidInput { .. } | Error::Design(_) | Error::Parse { .. } => {
            PyValueError::new_err(msg)
        }
        Error::Io { .. } => PyOSError::new_err(msg),
        Error::Gpu(_) | Error::Numerical(_) | Error::Inconsistent(_) => {
            PyRuntimeError::new_err(msg)
        }
    }
}

/// A field's Python name is its key (`steps_per_period`).
fn kw_name(key: &str) -> String {
    key.to_string()
}

/// A serialisable library value as Python objects, through the same JSON the CLI prints (so a
/// dict equals the CLI's `--json` object key for key and bit for bit).
fn to_py<'py>(py: Python<'py>, v: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise a result: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A Python object (dicts, lists, numbers, numpy arrays and scalars) as JSON text, for the
/// library's own parsers (the configuration, a Fourier series).
fn dumps(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let kw = PyDict::new(py);
    kw.set_item(
        "default",
        py.import("operator")?
            .call_method1("methodcaller", ("tolist",))?,
    )?;
    py.import("json")?
        .call_method("dumps", (obj,), Some(&kw))?
        .extract()
}

/// A Python section value (dicts, lists, tuples, numbers, strings, numpy arrays and scalars)
/// as TOML, as the configuration file would hold it. Floats keep NaN and the infinities (TOML
/// has them; JSON does not), so the configuration's own checks name the key and the range, and
/// `inf` is a rigid bearing as documented. `None` is refused naming its key (`at`, e.g.
/// `mdof.motor_inertia_kg_m2`): an absent value is a key left out.
fn py_to_toml(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyFloat, PyInt, PyString, PyTuple};
    let here = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    let name = if at.is_empty() { "Config" } else { at };
    if obj.is_none() {
        return Err(PyValueError::new_err(format!(
            "{name}: None is not a value; leave the key out for its default"
        )));
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        let v: i64 = obj.extract().map_err(|_| {
            PyValueError::new_err(format!("{name}: the integer does not fit in 64 bits"))
        })?;
        return Ok(toml::Value::Integer(v));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::map::Map::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{name}: keys must be strings")))?;
            let v = py_to_toml(&v, &here(&k))?;
            t.insert(k, v);
        }
        return Ok(toml::Value::Table(t));
    }
    let items: Option<Vec<Bound<'_, PyAny>>> = if let Ok(l) = obj.cast::<PyList>() {
        Some(l.iter().collect())
    } else if let Ok(t) = obj.cast::<PyTuple>() {
        Some(t.iter().collect())
    } else {
        None
    };
    if let Some(items) = items {
        return items
            .iter()
            .enumerate()
            .map(|(i, v)| py_to_toml(v, &format!("{name}[{i}]")))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    if obj.hasattr("tolist")? {
        return py_to_toml(&obj.call_method0("tolist")?, at);
    }
    Err(PyValueError::new_err(format!(
        "{name}: a value of type {} (allowed: numbers, strings, booleans, lists and dicts)",
        obj.get_type().name()?
    )))
}

/// A `Vec<f64>` moved into a 1-D float64 numpy array (no copy).
fn arr1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    v.into_pyarray(py)
}

/// Rows of `[f64; 2]` as an `(n, 2)` float64 numpy array (the flat buffer is moved, no copy).
fn arr_n2<'py>(py: Python<'py>, rows: &[[f64; 2]]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    let a = Array2::from_shape_vec((rows.len(), 2), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// The gear pair, its material, operating point, wear and dynamics settings: gearwear's whole
/// configuration, validated.
///
/// ``Config()`` is the study's pair (Table 1) and its light-load dynamics case.
/// ``Config(toml)`` parses a TOML string (every field optional; the format of
/// ``gearwear config`` and docs/config.md). ``Config(path=FILE)`` reads a TOML file (measured
/// profile paths in it are relative to the file). ``Config(dynamics={"load": 0.08},
/// wear={...})`` sets fields section by section, as the TOML file would. Bad input raises
/// ``ValueError`` naming the key (``dynamics.load``), the value and the allowed range.
#[pyclass(name = "Config", module = "gearwear", frozen)]
struct PyConfig {
    inner: Config,
}

#[pymethods]
impl PyConfig {
    #[new]
    #[pyo3(signature = (toml = None, *, path = None, **sections))]
    fn new(
        _py: Python<'_>,
        toml: Option<&str>,
        path: Option<PathBuf>,
        sections: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let given = [
            toml.is_some(),
            path.is_some(),
            sections.is_some_and(|s| !s.is_empty()),
        ]
        .iter()
        .filter(|g| **g)
        .count();
        if given > 1 {
            return Err(PyValueError::new_err(
                "Config takes one source: a TOML string, path=FILE, or section keyword \
                 arguments (dynamics={...}), not several",
            ));
        }
        let inner = if let Some(text) = toml {
            Config::from_toml_str(text).map_err(py_err)?
        } else if let Some(p) = path {
            Config::load(Some(&p)).map_err(py_err)?
        } else if let Some(s) = sections.filter(|s| !s.is_empty()) {
            let value = py_to_toml(s.as_any(), "")?;
            let text = toml::to_string(&value)
                .map_err(|e| PyValueError::new_err(format!("Config sections: {e}")))?;
            Config::from_toml_str(&text).map_err(py_err)?
        } else {
            Config::default()
        };
        Ok(PyConfig { inner })
    }

    /// The whole configuration as TOML, one comment per field (``gearwear config``).
    fn to_toml(&self) -> String {
        self.inner.to_commented_toml()
    }

    /// The whole configuration as a dict of sections.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner)
    }

    fn __repr__(&self) -> String {
        let d = &self.inner.dynamics;
        format!(
            "gearwear.Config(z = {}/{}, load = {}, omega = {}, model = {})",
            self.inner.gear.driving.teeth, self.inner.gear.driven.teeth, d.load, d.omega, d.model
        )
    }
}

fn config_of(c: Option<PyRef<'_, PyConfig>>) -> Config {
    c.map(|c| c.inner.clone()).unwrap_or_default()
}

/// Geometry of the gear pair: working pressure angle, centre distance, radii, contact ratio,
/// active profiles (lengths in mm, angles in rad and deg, forces in N).
///
/// Returns the dict ``gearwear geometry --json`` prints (same keys, same numbers).
#[pyfunction]
#[pyo3(signature = (config = None))]
fn geometry<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = config_of(config);
    let r = py
        .detach(|| gearwear::gear::GearPair::new(&c).map(|p| p.report()))
        .map_err(py_err)?;
    to_py(py, &r)
}

/// Mesh stiffness over one mesh period (potential-energy method), optionally worn, and its
/// Fourier fit.
///
/// ``wear_cycles``: driven-gear load cycles of Archard wear at the configured coefficient
/// (0: unworn). ``samples``: samples per mesh period (default ``stiffness.samples_per_period``).
/// ``harmonics``: Fourier harmonics (default ``dynamics.harmonics``).
///
/// Returns the dict of ``gearwear stiffness --json`` (stiffness in N/m), except that the curve
/// is given as arrays instead of the ``samples`` list: ``phase`` (mesh periods, float64),
/// ``k_n_per_m`` (N/m, float64) and ``pairs`` (pairs in contact, int64), each of length
/// ``samples``; and ``fourier["cos"]``, ``fourier["sin"]`` are float64 arrays of length
/// ``harmonics`` (of ``k / K_m0``, dimensionless).
#[pyfunction]
#[pyo3(signature = (config = None, *, wear_cycles = 0.0, samples = None, harmonics = None))]
fn stiffness<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    wear_cycles: f64,
    samples: Option<i64>,
    harmonics: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = config_of(config);
    let mut rep = py
        .detach(|| {
            gearwear::study::stiffness_summary::report_for(
                c,
                wear_cycles,
                samples,
                harmonics,
                &kw_name,
            )
        })
        .map_err(py_err)?;
    let samples = std::mem::take(&mut rep.summary.samples);
    let fourier = rep.summary.fourier.clone();
    let d = to_py(py, &rep.summary)?.cast_into::<PyDict>()?;
    let phase: Vec<f64> = samples.iter().map(|s| s.phase).collect();
    let k: Vec<f64> = samples.iter().map(|s| s.k_n_per_m).collect();
    let pairs: Vec<i64> = samples.iter().map(|s| s.pairs as i64).collect();
    d.del_item("samples")?;
    d.set_item("phase", arr1(py, phase))?;
    d.set_item("k_n_per_m", arr1(py, k))?;
    d.set_item("pairs", pairs.into_pyarray(py))?;
    let f = d
        .get_item("fourier")?
        .ok_or_else(|| PyRuntimeError::new_err("stiffness: no `fourier` in the summary"))?
        .cast_into::<PyDict>()?;
    f.set_item("cos", arr1(py, fourier.cos))?;
    f.set_item("sin", arr1(py, fourier.sin))?;
    Ok(d.into_any())
}

/// Archard wear of both profiles over load cycles and the reduction of the mean mesh
/// stiffness it causes.
///
/// ``cycles``: driven-gear load cycles (default ``wear.cycles``); ``steps``: K uniform profile
/// updates, or ``wear_tol``: the adaptive step's tolerance (the default, 0.01, as ``gearwear
/// wear``; not both); ``report_at``: cycle counts to report (default: the study's 2e6, 6e6, 1e7
/// not above ``cycles``; ``cycles`` itself always).
///
/// Returns a dict: ``wear_coefficient_m2_per_n``; ``history_cycles`` and
/// ``history_reduction_percent`` (float64 arrays, one entry per profile update from 0: the
/// ``stiffness_reduction_history`` of ``gearwear wear --json``); ``snapshots``, one dict per
/// reported cycle count with ``cycles``, ``reduction_percent`` and, for ``"driving"`` and
/// ``"driven"``, the whole profile as float64 arrays ``pressure_angle_rad``, ``radius_mm`` and
/// ``depth_um`` (the CLI's JSON decimates them to about 200 points); ``steps``, the profile
/// updates made, and for an adaptive run ``verdict`` (the CLI's ``control.verdict``). With a
/// ``[duty_cycle]`` in the configuration the run is over that spectrum (adaptive steps only, as
/// ``gearwear wear``; ``cycles`` as there) and ``duty_cycle_bins`` lists its bins (the CLI's
/// ``duty_cycle.bins``: ``torque_nm``, ``driven_speed_rpm``, ``share``, ``cycles``,
/// ``wear_share``).
#[pyfunction]
#[pyo3(signature = (config = None, *, cycles = None, steps = None, wear_tol = None, report_at = None))]
fn wear<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    cycles: Option<f64>,
    steps: Option<i64>,
    wear_tol: Option<f64>,
    report_at: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyAny>> {
    // A `[duty_cycle] csv` read into its bins, as `gearwear wear` does.
    let (mut c, _) = gearwear::wear::duty_cycle_csv::resolve(&config_of(config)).map_err(py_err)?;
    let cycles = match &c.duty_cycle {
        Some(d) => {
            if let Some(k) = steps {
                return Err(py_err(Error::invalid(
                    "steps",
                    k,
                    "absent with a [duty_cycle] (adaptive steps only, as `gearwear wear`)",
                )));
            }
            gearwear::wear::duty_cycle::total_cycles(&c, d, cycles).map_err(py_kw_err)?
        }
        None => gearwear::wear::check_cycles("cycles", cycles.unwrap_or(c.wear.cycles))
            .map_err(py_err)?,
    };
    if let Some(steps) = steps {
        if !(1..=100_000).contains(&steps) {
            return Err(py_err(Error::invalid(
                "steps",
                steps,
                "integer in [1, 100000]",
            )));
        }
        if let Some(t) = wear_tol {
            return Err(py_err(Error::invalid(
                "wear_tol",
                t,
                "not together with steps (uniform updates)",
            )));
        }
        c.wear.steps = steps as usize;
    }
    if let Some(t) = wear_tol {
        if !(t.is_finite() && t > 0.0 && t < 1.0) {
            return Err(py_err(Error::invalid(
                "wear_tol",
                t,
                "(0, 1) (relative to the largest depth)",
            )));
        }
    }
    let report_at: Vec<f64> = match report_at {
        Some(v) => {
            if let Some(bad) = v
                .iter()
                .find(|r| !(r.is_finite() && **r >= 0.0 && **r <= cycles))
            {
                return Err(py_err(Error::invalid(
                    "report_at",
                    gearwear::error::fmt_num(*bad),
                    format!(
                        "cycle counts in [0, cycles = {}]",
                        gearwear::error::fmt_num(cycles)
                    ),
                )));
            }
            v
        }
        None => gearwear::wear::STUDY_TABLE3
            .iter()
            .map(|r| r.0)
            .filter(|&n| n > 0.0 && n <= cycles)
            .collect(),
    };
    let tol = wear_tol.unwrap_or(gearwear::wear::control::DEFAULT_WEAR_TOL);
    let (hist, pair, bins) = py
        .detach(|| {
            let pair = gearwear::gear::GearPair::new(&c)?;
            if c.duty_cycle.is_some() {
                let d = gearwear::wear::duty_cycle::run_duty_cycle(
                    &c,
                    Some(cycles),
                    &report_at,
                    tol,
                    false,
                )?;
                return Ok((d.history, pair, Some(d.bins)));
            }
            match steps {
                Some(k) => gearwear::wear::run_history(&c, cycles, k as usize, &report_at),
                None => gearwear::wear::adaptive_history::run_history_adaptive(
                    &c, cycles, &report_at, tol, false,
                ),
            }
            .map(|h| (h, pair, None))
        })
        .map_err(py_kw_err)?;
    let d = PyDict::new(py);
    if let Some(b) = &bins {
        d.set_item("duty_cycle_bins", to_py(py, b)?)?;
    }
    d.set_item("wear_coefficient_m2_per_n", hist.wear_coefficient_m2_per_n)?;
    d.set_item("steps", hist.reduction_history.len() - 1)?;
    if let Some(ctl) = &hist.control {
        d.set_item("verdict", &ctl.verdict)?;
    }
    d.set_item(
        "history_cycles",
        arr1(py, hist.reduction_history.iter().map(|r| r.0).collect()),
    )?;
    d.set_item(
        "history_reduction_percent",
        arr1(py, hist.reduction_history.iter().map(|r| r.1).collect()),
    )?;
    let snaps = PyList::empty(py);
    for s in &hist.snapshots {
        let w = gearwear::wear::tooth_wear(&pair, &s.state);
        let sd = PyDict::new(py);
        sd.set_item("cycles", s.cycles)?;
        sd.set_item("reduction_percent", s.stiffness.reduction_percent)?;
        for (name, gear, tw) in [
            ("driving", &pair.driving, &w[0]),
            ("driven", &pair.driven, &w[1]),
        ] {
            let g = PyDict::new(py);
            g.set_item(
                "pressure_angle_rad",
                arr1(
                    py,
                    tw.roll_m
                        .iter()
                        .map(|&r| gear.pressure_angle_at_roll(r))
                        .collect(),
                ),
            )?;
            g.set_item(
                "radius_mm",
                arr1(
                    py,
                    tw.roll_m
                        .iter()
                        .map(|&r| gear.radius_at_roll(r) * 1e3)
                        .collect(),
                ),
            )?;
            g.set_item(
                "depth_um",
                arr1(py, tw.depth_m.iter().map(|&d| d * 1e6).collect()),
            )?;
            sd.set_item(name, g)?;
        }
        snaps.append(sd)?;
    }
    d.set_item("snapshots", snaps)?;
    Ok(d.into_any())
}

/// A library error whose checks use the CLI's flags (`--wear-tol`, "or give `--profile
/// FILE`") with every flag named as the keyword argument (`wear_tol`, `profile=FILE`), in the
/// field, the value, the allowed range and a numerical failure's text
/// ([`gearwear::error::keyword_spelling`]): the wrapper's renaming of flags to keywords.
fn py_kw_err(e: Error) -> PyErr {
    py_err(gearwear::error::with_keyword_spelling(e))
}

/// A non-negative integer keyword argument as `u32`, naming it.
fn u32_arg(name: &str, v: i64) -> PyResult<u32> {
    u32::try_from(v).map_err(|_| {
        py_err(Error::invalid(
            name,
            v,
            format!("an integer in [0, {}]", u32::MAX),
        ))
    })
}

/// The wear–dynamics loop over the config's ``[duty_cycle]`` (``gearwear wear --dynamic``
/// with a duty cycle; issue 22): every adaptive wear step solves the dynamics of every bin at
/// the current profile, each at ``F_m T_i / T`` and ``w_h n_i / n``, and advances the profiles
/// by the share-weighted increments.
///
/// ``cycles``: the run's load cycles (default ``[wear] cycles``, or the bins' ``cycles``);
/// ``load``: the mean load F_m at the ``[operating]`` torque (default ``dynamics.load``);
/// ``steps_per_period``, ``periods``, ``transient``: each solve's RK4 steps per mesh period,
/// mesh periods and discarded periods (default ``[dynamics]``); ``series_periods``: recorded
/// periods per solve (default 240); ``wear_tol``, ``regime_resolution``: the controller's
/// tolerance and the transition bracket; ``check_convergence``: rerun at a quarter of the
/// tolerance; ``equivalent_torque``: also the dynamics at the spectrum's equivalent single
/// torque; ``exact_every``: compare the fast worn stiffness with the exact one every that many
/// accepted steps (0: never; default 10, as the CLI).
///
/// Returns the dict of ``gearwear wear --dynamic --json`` with that ``[duty_cycle]``
/// (``bins`` with each bin's ``steps``, ``transitions`` and final class, ``profiles``,
/// ``adaptive``, ``parameters``), key for key.
#[pyfunction]
#[pyo3(signature = (config = None, *, cycles = None, load = None, steps_per_period = None,
    periods = None, transient = None, series_periods = 240, wear_tol = None,
    regime_resolution = None, check_convergence = false, equivalent_torque = false,
    exact_every = 10))]
#[allow(clippy::too_many_arguments)]
fn wear_dynamic_duty<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    cycles: Option<f64>,
    load: Option<f64>,
    steps_per_period: Option<i64>,
    periods: Option<i64>,
    transient: Option<i64>,
    series_periods: i64,
    wear_tol: Option<f64>,
    regime_resolution: Option<f64>,
    check_convergence: bool,
    equivalent_torque: bool,
    exact_every: i64,
) -> PyResult<Bound<'py, PyAny>> {
    use gearwear::wear::dynamic::{adaptive, duty, DynamicWearSpec};
    let (c, _) = gearwear::wear::duty_cycle_csv::resolve(&config_of(config)).map_err(py_err)?;
    let Some(dc) = &c.duty_cycle else {
        return Err(py_err(Error::invalid(
            "config.duty_cycle",
            "absent",
            "a [duty_cycle] section (the constant-load loop is `gearwear wear --dynamic`)",
        )));
    };
    let cycles = gearwear::wear::duty_cycle::total_cycles(&c, dc, cycles).map_err(py_kw_err)?;
    let a = adaptive::AdaptiveSpec::new(
        wear_tol.unwrap_or(adaptive::DEFAULT_WEAR_TOL),
        regime_resolution.unwrap_or(adaptive::DEFAULT_REGIME_RESOLUTION),
    )
    .map_err(py_kw_err)?;
    if let Some(v) = load {
        gearwear::config::param::Param::Load
            .check("load", v)
            .map_err(py_err)?;
    }
    let d = &c.dynamics;
    let series_periods = u32_arg("series_periods", series_periods)?;
    if series_periods == 0 {
        return Err(py_err(Error::invalid("series_periods", 0, ">= 1")));
    }
    let spec = DynamicWearSpec {
        cycles,
        blocks: gearwear::wear::dynamic::check_blocks(cycles, None, None).map_err(py_kw_err)?,
        exact_every: u32_arg("exact_every", exact_every)? as usize,
        params: gearwear::dynamics::TrajectoryParams {
            load: load.unwrap_or(d.load),
            ..d.params()
        },
        psi_rad: d.psi_rad,
        settings: gearwear::dynamics::IntegrationSettings {
            steps_per_period: steps_per_period
                .map_or(Ok(d.steps_per_period), |v| u32_arg("steps_per_period", v))?,
            periods: periods.map_or(Ok(d.periods), |v| u32_arg("periods", v))?,
            transient: transient.map_or(Ok(d.transient), |v| u32_arg("transient", v))?,
            ..gearwear::dynamics::IntegrationSettings::default()
        },
        series_periods,
        check_convergence,
        adaptive: Some(a),
    };
    let r = py
        .detach(|| {
            duty::run(
                &c,
                &spec,
                a,
                equivalent_torque,
                &gearwear::backend::CpuBackend::new(),
            )
        })
        .map_err(py_kw_err)?;
    to_py(py, &r)
}

/// Run-up and coast-down through the resonances (``gearwear runup``; issue 22): the model
/// integrated on the CPU (f64) while the speed ramps, the phase the integral of the mesh
/// frequency, beside the stationary response.
///
/// ``from_rpm``, ``to_rpm``: driven-gear speeds at the ends of a linear ramp; ``over``: its
/// duration, s, or ``over_periods``: in mesh periods; ``profile``: a CSV speed profile
/// (``time_s, driven_speed_rpm``) instead; ``direction``: ``"up"``, ``"down"`` or ``"both"``;
/// ``model``: the dynamic model (default ``[dynamics] model``); ``load``: mean load F_m;
/// ``wear_cycles``: wear cycles of the stiffness state; ``settle_periods``: mesh periods at
/// the start speed before the ramp; ``window_periods``, ``hop_periods``: the sliding window
/// and its hop, mesh periods; ``table_oversample``: a tabulated curve at this many times the
/// 2S nodes; ``stationary``: values of the stationary response beside the ramps (0: none);
/// ``check_convergence``: every ramp also at twice the steps per period, compared (its
/// ``convergence`` per ramp).
///
/// Returns the dict of ``gearwear runup --json`` (``ramps`` with each ramp's ``jumps``, the
/// inputs, ``stationary_jumps``), each ramp with ``per_window`` added: a dict of float64 arrays
/// per window (``time_s``, ``omega``, ``driven_speed_rpm``, ``x_min``, ``x_max``,
/// ``peak_to_peak``, ``mean``, ``rms``, ``dynamic_factor``, ``contact_loss_fraction``,
/// ``back_contact_fraction``), the columns of ``runup.csv``.
#[pyfunction]
#[pyo3(signature = (config = None, *, from_rpm = None, to_rpm = None, over = None,
    over_periods = None, profile = None, direction = "both", model = None, load = None,
    wear_cycles = 0.0, settle_periods = 200, window_periods = 10, hop_periods = 2,
    table_oversample = 8, stationary = 41, check_convergence = false))]
#[allow(clippy::too_many_arguments)]
fn runup<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    from_rpm: Option<f64>,
    to_rpm: Option<f64>,
    over: Option<f64>,
    over_periods: Option<f64>,
    profile: Option<PathBuf>,
    direction: &str,
    model: Option<&str>,
    load: Option<f64>,
    wear_cycles: f64,
    settle_periods: i64,
    window_periods: i64,
    hop_periods: i64,
    table_oversample: i64,
    stationary: i64,
    check_convergence: bool,
) -> PyResult<Bound<'py, PyAny>> {
    use gearwear::report::runup_inputs::{prepare, RunupInputs};
    let c = config_of(config);
    let inputs = RunupInputs {
        from_rpm,
        to_rpm,
        over_s: over,
        over_periods,
        profile,
        direction: direction.to_string(),
        model: parse_model(model)?,
        load,
        wear_cycles,
        settle_periods: u32_arg("settle_periods", settle_periods)?,
        window_periods: u32_arg("window_periods", window_periods)?,
        hop_periods: u32_arg("hop_periods", hop_periods)?,
        table_oversample: u32_arg("table_oversample", table_oversample)?,
        stationary: u32_arg("stationary", stationary)?,
        check_convergence,
    };
    let r = py
        .detach(|| prepare(&c, &inputs)?.run())
        .map_err(py_kw_err)?;
    let d = to_py(py, &r.json)?.cast_into::<PyDict>()?;
    let ramps = d
        .get_item("ramps")?
        .ok_or_else(|| PyRuntimeError::new_err("runup: the summary has no `ramps`"))?;
    for (k, (_, run)) in r.runs.iter().enumerate() {
        let ws = &run.windows;
        let col = |f: &dyn Fn(&gearwear::response::runup::RampWindow) -> f64| {
            arr1(py, ws.iter().map(f).collect())
        };
        let w = PyDict::new(py);
        w.set_item("time_s", col(&|x| r.scale.s_of_tau(x.tau)))?;
        w.set_item("omega", col(&|x| x.omega))?;
        w.set_item("driven_speed_rpm", col(&|x| r.scale.rpm_of_omega(x.omega)))?;
        w.set_item("x_min", col(&|x| x.x_min))?;
        w.set_item("x_max", col(&|x| x.x_max))?;
        w.set_item("peak_to_peak", col(&|x| x.peak_to_peak()))?;
        w.set_item("mean", col(&|x| x.mean))?;
        w.set_item("rms", col(&|x| x.rms))?;
        w.set_item("dynamic_factor", col(&|x| x.dynamic_factor))?;
        w.set_item("contact_loss_fraction", col(&|x| x.contact_loss_fraction))?;
        w.set_item("back_contact_fraction", col(&|x| x.back_contact_fraction))?;
        ramps.get_item(k)?.set_item("per_window", w)?;
    }
    Ok(d.into_any())
}

/// Rows as a 2-D float64 numpy array `rows x (longest row)`, shorter rows padded with 0 (the
/// load and share of a pair slot not in contact), moved into numpy without a copy.
fn arr2_padded<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let w = rows.iter().map(Vec::len).max().unwrap_or(0);
    let flat: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.iter().copied().chain(std::iter::repeat(0.0)).take(w))
        .collect();
    let a = Array2::from_shape_vec((rows.len(), w), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

/// Loaded tooth contact over one mesh period at the configured torque (or ``torque_nm``, N m,
/// in [1e-6, 1e7] as for the CLI), with the configured profile modifications and, after
/// ``wear_cycles`` (0: unworn), wear as a deviation of the flanks (``gearwear contact``). ``samples``: mesh positions per period
/// (default ``stiffness.samples_per_period``).
///
/// Returns the dict of ``gearwear contact --json`` with its per-position lists as float64
/// arrays of length ``samples``: ``ste_um`` (loaded static transmission error, um),
/// ``kinematic_te_um`` (um), ``ste_urad`` (urad), ``effective_stiffness_n_per_m`` (N/m),
/// ``loaded_pairs`` (int64); ``pair_load_n`` (N) and ``pair_share`` as ``(samples, slots)``
/// arrays (slot j: the pair at (Y + j) base pitches; 0 where that pair is not in contact); ``ste_harmonics_um`` (um); and ``contact_pressure`` as a dict of arrays
/// (``position_mm``, ``driving_diameter_mm``, ``driven_diameter_mm``, ``load_n``,
/// ``max_pressure_mpa``).
#[pyfunction]
#[pyo3(signature = (config = None, *, torque_nm = None, wear_cycles = 0.0, samples = None))]
fn contact<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    torque_nm: Option<f64>,
    wear_cycles: f64,
    samples: Option<i64>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = config_of(config);
    let out = py
        .detach(|| {
            gearwear::study::contact_summary::run_for(
                c,
                torque_nm,
                wear_cycles,
                samples,
                false,
                &kw_name,
            )
        })
        .map_err(py_err)?
        .summary;
    let d = to_py(py, &out)?.cast_into::<PyDict>()?;
    d.set_item("ste_um", arr1(py, out.ste_um))?;
    d.set_item("kinematic_te_um", arr1(py, out.kinematic_te_um))?;
    d.set_item("ste_urad", arr1(py, out.ste_urad))?;
    d.set_item(
        "effective_stiffness_n_per_m",
        arr1(py, out.effective_stiffness_n_per_m),
    )?;
    d.set_item("ste_harmonics_um", arr1(py, out.ste_harmonics_um))?;
    let pairs: Vec<i64> = out.loaded_pairs.iter().map(|&p| p as i64).collect();
    d.set_item("loaded_pairs", pairs.into_pyarray(py))?;
    d.set_item("pair_load_n", arr2_padded(py, &out.pair_load_n)?)?;
    d.set_item("pair_share", arr2_padded(py, &out.pair_share)?)?;
    let p = PyDict::new(py);
    let cp = &out.contact_pressure;
    p.set_item(
        "position_mm",
        arr1(py, cp.iter().map(|q| q.position_mm).collect()),
    )?;
    p.set_item(
        "driving_diameter_mm",
        arr1(py, cp.iter().map(|q| q.driving_diameter_mm).collect()),
    )?;
    p.set_item(
        "driven_diameter_mm",
        arr1(py, cp.iter().map(|q| q.driven_diameter_mm).collect()),
    )?;
    p.set_item("load_n", arr1(py, cp.iter().map(|q| q.load_n).collect()))?;
    p.set_item(
        "max_pressure_mpa",
        arr1(py, cp.iter().map(|q| q.max_pressure_mpa).collect()),
    )?;
    d.set_item("contact_pressure", p)?;
    Ok(d.into_any())
}

/// The stiffness argument of `simulate` and `ensemble`: a path to a Fourier JSON file, or the
/// same object as a dict (`{"harmonics", "a0", "cos", "sin"}`).
fn fourier_arg(py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<(FourierSeries, String)> {
    if let Ok(d) = v.cast::<PyDict>() {
        let text = dumps(py, d.as_any())?;
        let s = FourierSeries::from_json_str(&text).map_err(py_err)?;
        let label = format!("Fourier series ({} harmonics)", s.harmonics);
        return Ok((s, label));
    }
    let p: PathBuf = v.extract().map_err(|_| {
        PyValueError::new_err(
            "invalid value for `stiffness`: not a path or a dict (allowed: a Fourier JSON file, \
             or a dict with harmonics, a0, cos, sin)",
        )
    })?;
    match StiffnessInput::from_file(&p).map_err(py_err)? {
        StiffnessInput::Fourier { series, label } => Ok((series, label)),
        StiffnessInput::Gear => unreachable!("from_file gives a Fourier series"),
    }
}

fn parse_model(model: Option<&str>) -> PyResult<Option<ModelKind>> {
    model
        .map(|m| m.parse::<ModelKind>().map_err(py_err))
        .transpose()
}

/// Integrate one trajectory of the gear dynamics on the CPU (f64, RK4) and classify it.
///
/// Every model argument defaults to the config's ``[dynamics]`` section (the study's
/// light-load case by default). ``load``: mean load F_m; ``wear_cycles``: wear cycles N of the
/// driven gear (0 unworn); ``omega``: mesh frequency ratio w_h = omega_h / omega_n;
/// ``damping``: damping ratio xi; ``backlash``: half backlash b; ``fh``: excitation amplitude
/// factor f_h; ``psi``: excitation phase, rad; ``x0``, ``v0``: initial state; ``periods``: mesh
/// periods integrated (transient included); ``transient``: periods discarded;
/// ``steps_per_period``: RK4 steps per mesh period S; ``harmonics``: Fourier harmonics of the
/// gear stiffness; ``stiffness``: a Fourier JSON file or dict instead of the gear physics;
/// ``model``: ``"study"``, ``"pairwise"``, ``"friction"``, ``"mdof"`` or ``"linear"``; ``check_convergence``: rerun at 2S and
/// compare. All quantities are the model's nondimensional ones unless the name says a unit.
///
/// Returns the dict of ``gearwear simulate --json`` (``class``, ``period``,
/// ``lyapunov_per_period``, ``parameters``, ...), with ``poincare`` as an ``(n, 2)`` float64
/// array of ``[x, x']`` and ``final_state`` as a float64 array, plus ``label``
/// (``"periodic-1"``, ``"chaotic"``, ...), the time history ``series_mesh_periods`` and
/// ``series_x`` (float64 arrays: the last recorded periods at 16 samples per period) and the
/// amplitude spectrum of x, ``spectrum_frequency_ratio`` (in units of w_h) and
/// ``spectrum_amplitude`` (float64 arrays; empty when the trajectory diverged).
#[pyfunction]
#[pyo3(signature = (config = None, *, load = None, wear_cycles = None, omega = None,
    damping = None, backlash = None, fh = None, psi = None, x0 = None, v0 = None,
    periods = None, transient = None, steps_per_period = None, harmonics = None,
    stiffness = None, model = None, check_convergence = false))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    load: Option<f64>,
    wear_cycles: Option<f64>,
    omega: Option<f64>,
    damping: Option<f64>,
    backlash: Option<f64>,
    fh: Option<f64>,
    psi: Option<f64>,
    x0: Option<f64>,
    v0: Option<f64>,
    periods: Option<i64>,
    transient: Option<i64>,
    steps_per_period: Option<i64>,
    harmonics: Option<i64>,
    stiffness: Option<&Bound<'py, PyAny>>,
    model: Option<&str>,
    check_convergence: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let c = config_of(config);
    let stiffness = match stiffness {
        Some(v) => {
            let (series, label) = fourier_arg(py, v)?;
            StiffnessInput::Fourier { series, label }
        }
        None => StiffnessInput::Gear,
    };
    let harmonics = match harmonics {
        Some(h) if h < 0 => {
            return Err(py_err(Error::invalid(
                "harmonics",
                h,
                format!("integer in [1, {}]", gearwear::config::MAX_HARMONICS),
            )))
        }
        h => h.map(|h| h as usize),
    };
    let inputs = SimulateInputs {
        load,
        wear_cycles,
        omega,
        damping,
        backlash,
        fh,
        psi,
        x0,
        v0,
        periods,
        transient,
        steps_per_period,
        harmonics,
        stiffness,
        model: parse_model(model)?,
    };
    let sim = py
        .detach(|| {
            let spec = inputs.resolve(&c, &kw_name)?;
            gearwear::simulation::simulate(&spec, check_convergence)
        })
        .map_err(py_err)?;
    let summary = sim.summary();
    let d = to_py(py, &summary)?.cast_into::<PyDict>()?;
    d.set_item("label", sim.analysis.classification.label())?;
    d.set_item("poincare", arr_n2(py, &summary.poincare)?)?;
    d.set_item("final_state", arr1(py, summary.final_state.clone()))?;
    let s = &sim.problem.settings;
    let ssp = s.series_samples_per_period as usize;
    let first = (s.periods - s.series_periods) as f64;
    let x = sim.solution.series_of(0).to_vec();
    let t: Vec<f64> = (0..x.len())
        .map(|m| first + m as f64 / ssp.max(1) as f64)
        .collect();
    d.set_item("series_mesh_periods", arr1(py, t))?;
    d.set_item("series_x", arr1(py, x))?;
    let (f, a) = match sim.analysis.spectrum {
        Some(sp) => (sp.frequency_ratio, sp.amplitude),
        None => (Vec::new(), Vec::new()),
    };
    d.set_item("spectrum_frequency_ratio", arr1(py, f))?;
    d.set_item("spectrum_amplitude", arr1(py, a))?;
    Ok(d.into_any())
}

/// One column of `trajectories.csv` as numpy wants it: int64 when every cell is a whole
/// number, float64 when every cell is a number or empty (empty is NaN: a period where none
/// was found), else the strings.
enum Column {
    Int(Vec<i64>),
    Float(Vec<f64>),
    Text(Vec<String>),
}

fn read_columns(path: &std::path::Path) -> Result<Vec<(String, Column)>, Error> {
    let mut rd = csv::Reader::from_path(path).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for rec in rd.records() {
        let rec = rec.map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        for (k, v) in rec.iter().enumerate().take(header.len()) {
            cells[k].push(v.to_string());
        }
    }
    Ok(header
        .into_iter()
        .zip(cells)
        .map(|(name, col)| {
            let c = if col.iter().all(|v| v.parse::<i64>().is_ok()) {
                Column::Int(col.iter().map(|v| v.parse().unwrap_or(0)).collect())
            } else if col.iter().all(|v| v.is_empty() || v.parse::<f64>().is_ok()) {
                Column::Float(
                    col.iter()
                        .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                        .collect(),
                )
            } else {
                Column::Text(col)
            };
            (name, c)
        })
        .collect())
}

/// Integrate an ensemble — a sweep, a Monte Carlo sample, or both — on the CPU or a GPU, and
/// classify every trajectory (``gearwear ensemble``).
///
/// ``sweep``: grid axes ``"NAME=LO:HI:N"`` (the first varying slowest); ``sample``:
/// distributions ``"NAME=lognormal:MEDIAN:SIGMA"``, ``"NAME=normal:MEAN:SD"`` or
/// ``"NAME=uniform:LO:HI"``; NAME is one of load, wear_cycles, wear_coefficient, omega,
/// damping, backlash, fh, x0, v0. ``trajectories``: Monte Carlo draws per grid point;
/// ``seed``: the generator's seed (results depend on (seed, id) only). Fixed values
/// (``load``, ``damping``, ``fh``, ``omega``, ``backlash``, ``x0``, ``v0``, ``psi`` in rad,
/// ``wear_cycles``, ``wear_coefficient`` in m^2/N) and the counts (``periods``,
/// ``transient``, ``steps_per_period``) default to the config's. ``stiffness``: one Fourier
/// series for every trajectory; ``model``: ``"study"``, ``"pairwise"``, ``"friction"``, ``"mdof"`` or ``"linear"``.
/// ``backend``: ``"cpu"``, ``"gpu"`` (an error when no adapter works) or ``"auto"`` (a
/// hardware GPU, else the CPU); ``adapter``: GPU adapter name (substring); ``precision``:
/// ``"f32"`` or ``"f64"`` (default f32 on a GPU, f64 on the CPU). ``out``: the output and
/// checkpoint directory (default: a temporary one, removed afterwards); ``resume``: continue
/// the run in ``out``; ``batch_size``: trajectories per batch. ``progress``: called as
/// ``progress(batches_done, batches_total)`` after each batch.
///
/// The GIL is released while batches run; Ctrl-C (or any exception from ``progress``) stops the
/// run after the batch in progress, with finished batches checkpointed in ``out``.
///
/// Returns a dict: ``columns``, the columns of ``trajectories.csv`` as numpy arrays (int64 for
/// ``id``, float64 for numbers with NaN where the file's cell is empty, str for ``class``);
/// ``summary``, the dict of ``summary.json`` (the CLI's ``--json``); ``run_id``;
/// ``backend`` (``"cpu"`` or ``"gpu"``); ``warning`` (why ``auto`` fell back, or None);
/// ``out`` (the directory, or None when it was temporary).
#[pyfunction]
#[pyo3(signature = (config = None, *, sweep = Vec::new(), sample = Vec::new(),
    trajectories = None, seed = 0, load = None, damping = None, fh = None, omega = None,
    backlash = None, x0 = None, v0 = None, psi = None, wear_cycles = None,
    wear_coefficient = None, periods = None, transient = None, steps_per_period = None,
    stiffness = None, model = None, backend = "auto", adapter = None, precision = None,
    out = None, resume = false, batch_size = None, progress = None))]
#[allow(clippy::too_many_arguments)]
fn ensemble<'py>(
    py: Python<'py>,
    config: Option<PyRef<'py, PyConfig>>,
    sweep: Vec<String>,
    sample: Vec<String>,
    trajectories: Option<i64>,
    seed: i64,
    load: Option<f64>,
    damping: Option<f64>,
    fh: Option<f64>,
    omega: Option<f64>,
    backlash: Option<f64>,
    x0: Option<f64>,
    v0: Option<f64>,
    psi: Option<f64>,
    wear_cycles: Option<f64>,
    wear_coefficient: Option<f64>,
    periods: Option<i64>,
    transient: Option<i64>,
    steps_per_period: Option<i64>,
    stiffness: Option<&Bound<'py, PyAny>>,
    model: Option<&str>,
    backend: &str,
    adapter: Option<String>,
    precision: Option<&str>,
    out: Option<PathBuf>,
    resume: bool,
    batch_size: Option<i64>,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let c = config_of(config);
    let whole = |name: &str, v: i64, lo: i64| -> PyResult<u64> {
        if v < lo {
            Err(py_err(Error::invalid(
                name,
                v,
                format!("a whole number in [{lo}, {}]", i64::MAX),
            )))
        } else {
            Ok(v as u64)
        }
    };
    let trajectories = trajectories
        .map(|n| whole("trajectories", n, 1))
        .transpose()?;
    let seed = whole("seed", seed, 0)?;
    let batch_size = batch_size.map(|n| whole("batch_size", n, 1)).transpose()?;
    let file_series = stiffness
        .map(|v| fourier_arg(py, v))
        .transpose()?
        .map(|s| s.0);
    let precision = precision
        .map(|p| p.parse::<Precision>().map_err(py_err))
        .transpose()?;
    let kind: gearwear::backend::select::BackendKind = backend
        .parse()
        .map_err(|_| py_err(Error::invalid("backend", backend, "cpu, gpu or auto")))?;
    let o = EnsembleOptions {
        sweep,
        sample,
        trajectories,
        seed,
        load,
        damping,
        fh,
        omega,
        backlash,
        x0,
        v0,
        psi,
        wear_cycles,
        wear_coefficient,
        periods,
        transient,
        steps_per_period,
        stiffness: file_series,
        model: parse_model(model)?,
        precision,
    };
    let (dir, keep) = match out {
        Some(p) => (p, true),
        None => (
            tempfile::Builder::new()
                .prefix("gearwear-ensemble-")
                .tempdir()
                .map_err(|e| PyOSError::new_err(format!("temporary directory: {e}")))?
                .keep(),
            false,
        ),
    };
    let stop: Mutex<Option<PyErr>> = Mutex::new(None);
    let result = py.detach(|| -> Result<_, Error> {
        let r = gearwear::ensemble::inputs::resolve_config(c, o.stiffness.is_none())?;
        let prepared = o.prepare(r, kind, adapter.as_deref(), &kw_name)?;
        let runner = prepared.runner();
        let opts = RunOptions {
            out: dir.clone(),
            mode: if resume {
                DirMode::Resume
            } else if keep {
                DirMode::Fresh
            } else {
                DirMode::Force
            },
            batch_size,
            shard: Shard::WHOLE,
            progress: false,
            max_batches: None,
        };
        let on_batch = |done: u64, total: u64| -> Result<(), Error> {
            Python::attach(|py| {
                let r = py.check_signals().and_then(|()| match &progress {
                    Some(cb) => cb.call1(py, (done, total)).map(|_| ()),
                    None => Ok(()),
                });
                match r {
                    Ok(()) => Ok(()),
                    Err(e) => {
                        *stop.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                        Err(Error::Inconsistent(format!(
                            "stopped after batch {done} of {total}"
                        )))
                    }
                }
            })
        };
        let report = runner::run_with(&runner, &opts, &on_batch)?;
        let summary = report
            .summary
            .ok_or_else(|| Error::Inconsistent("run stopped before its last batch".into()))?;
        let columns = read_columns(&dir.join("trajectories.csv"))?;
        Ok((
            summary,
            columns,
            report.run_id,
            prepared.family.clone(),
            prepared.warning.clone(),
        ))
    });
    let cleanup = || {
        if !keep {
            let _ = std::fs::remove_dir_all(&dir);
        }
    };
    let (summary, columns, run_id, family, warning) = match result {
        Ok(v) => v,
        Err(e) => {
            cleanup();
            if let Some(pe) = stop.lock().unwrap_or_else(|p| p.into_inner()).take() {
                return Err(pe);
            }
            return Err(py_err(e));
        }
    };
    cleanup();
    let np = py.import("numpy")?;
    let cols = PyDict::new(py);
    for (name, col) in columns {
        match col {
            Column::Int(v) => cols.set_item(name, v.into_pyarray(py))?,
            Column::Float(v) => cols.set_item(name, arr1(py, v))?,
            Column::Text(v) => cols.set_item(name, np.call_method1("asarray", (v,))?)?,
        }
    }
    let d = PyDict::new(py);
    d.set_item("columns", cols)?;
    d.set_item("summary", to_py(py, &summary)?)?;
    d.set_item("run_id", run_id)?;
    d.set_item("backend", family)?;
    d.set_item("warning", warning)?;
    d.set_item("out", keep.then(|| dir.to_string_lossy().into_owned()))?;
    Ok(d.into_any())
}

/// Classify a trajectory from your own data by the rules ``simulate`` and ``ensemble`` use:
/// periodic (with its period), quasi-periodic, chaotic or unresolved.
///
/// ``points``: Poincaré points ``[x, x']``, one per mesh period, oldest first (an ``(n, 2)``
/// array-like; dimensionless, the model's units). ``series``: optional ``x`` samples over whole
/// mesh periods, ``samples_per_period`` per period (gives the dominant frequency).
/// ``lyapunov_per_period`` and ``lyapunov_periods``: a largest Lyapunov exponent per mesh
/// period and the periods it was averaged over, if known. ``omega``: mesh frequency ratio w_h.
/// ``precision``: ``"f64"`` or ``"f32"``, the precision of the points (sets the return
/// tolerance).
///
/// Returns a dict: ``class``, ``period`` (or None), ``label``, ``lyapunov_per_period``,
/// ``lyapunov_per_tau``, ``zero_one_k``, ``dominant_frequency_ratio`` (None where not
/// computed) and ``reason`` (the evidence, in one line).
#[pyfunction]
#[pyo3(signature = (points, *, series = None, samples_per_period = 16,
    lyapunov_per_period = None, lyapunov_periods = None, omega = 1.0, precision = "f64"))]
#[allow(clippy::too_many_arguments)]
fn classify<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    series: Option<Vec<f64>>,
    samples_per_period: i64,
    lyapunov_per_period: Option<f64>,
    lyapunov_periods: Option<i64>,
    omega: f64,
    precision: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let precision: Precision = precision.parse().map_err(py_err)?;
    if !(0..=u32::MAX as i64).contains(&samples_per_period) {
        return Err(py_err(Error::invalid(
            "samples_per_period",
            samples_per_period,
            format!("integer in [1, {}]", u32::MAX),
        )));
    }
    let lyap = match (lyapunov_per_period, lyapunov_periods) {
        (None, None) => None,
        (Some(l), Some(p)) if (1..=u32::MAX as i64).contains(&p) => Some((l, p as u32)),
        (Some(_), None) => {
            return Err(py_err(Error::invalid(
                "lyapunov_periods",
                "(missing)",
                "the periods the exponent was averaged over, with lyapunov_per_period",
            )))
        }
        (None, Some(p)) => {
            return Err(py_err(Error::invalid(
                "lyapunov_per_period",
                "(missing)",
                format!("given with lyapunov_periods ({p})"),
            )))
        }
        (Some(_), Some(p)) => {
            return Err(py_err(Error::invalid(
                "lyapunov_periods",
                p,
                format!("integer in [1, {}]", u32::MAX),
            )))
        }
    };
    let arr = py
        .import("numpy")?
        .call_method1("asarray", (points, "float64"))?;
    let arr = arr.cast_into::<numpy::PyArray2<f64>>().map_err(|_| {
        PyValueError::new_err(
            "invalid value for `points`: not a 2-D array (allowed: an (n, 2) array of [x, x'])",
        )
    })?;
    let view = arr.readonly();
    let a = view.as_array();
    if a.ncols() != 2 {
        return Err(py_err(Error::invalid(
            "points",
            format!("shape ({}, {})", a.nrows(), a.ncols()),
            "an (n, 2) array of [x, x']",
        )));
    }
    let poincare: Vec<[f64; 2]> = a.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    let u = gearwear::report::classify_points::UserPoints {
        poincare,
        series: series.unwrap_or_default(),
        samples_per_period: samples_per_period as u32,
        lyapunov_per_period: lyap,
        omega,
        precision,
    };
    let c = py
        .detach(|| gearwear::report::classify_points::classify_points(&u))
        .map_err(py_err)?;
    let d = to_py(py, &c)?.cast_into::<PyDict>()?;
    for k in [
        "period",
        "lyapunov_per_period",
        "lyapunov_per_tau",
        "zero_one_k",
        "dominant_frequency_ratio",
    ] {
        if !d.contains(k)? {
            d.set_item(k, py.None())?;
        }
    }
    d.set_item("class", c.regime.to_string())?;
    d.set_item("label", c.label())?;
    Ok(d.into_any())
}

/// The version, whether the GPU backend is compiled in, and the output format versions
/// (``gearwear --version``).
#[pyfunction]
fn version_info() -> String {
    gearwear::version::long_version()
}

/// gearwear: surface wear and nonlinear dynamics of high-contact-ratio spur gears (the native
/// module; import `gearwear`).
#[pymodule]
fn _gearwear(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyConfig>()?;
    m.add_function(wrap_pyfunction!(geometry, m)?)?;
    m.add_function(wrap_pyfunction!(stiffness, m)?)?;
    m.add_function(wrap_pyfunction!(wear, m)?)?;
    m.add_function(wrap_pyfunction!(wear_dynamic_duty, m)?)?;
    m.add_function(wrap_pyfunction!(runup, m)?)?;
    m.add_function(wrap_pyfunction!(contact, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(ensemble, m)?)?;
    m.add_function(wrap_pyfunction!(classify, m)?)?;
    m.add_function(wrap_pyfunction!(version_info, m)?)?;
    m.add("__version__", gearwear::version::GEARWEAR_VERSION)?;
    m.add("GPU_BACKEND", gearwear::version::GPU_BACKEND)?;
    Ok(())
}
