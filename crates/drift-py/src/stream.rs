//! Streaming classes: one object per run, `update` per sample, `update_batch` per block,
//! state get/set to save and resume a run. Every class wraps one drift-core
//! [`Pipeline`] (compensation stage → filter); the plain filter classes run it with no
//! compensation, which passes the gyro through unchanged.

use crate::convert::{self, value_error, wxyz, Steps};
use drift_core::advanced::{PipelineState, StateError};
use drift_core::nalgebra::{UnitQuaternion, Vector3};
use drift_core::{CompensationMode, EarthFrame, FilterParams, Pipeline, Sample};
use imu_io::run::MISSING;
use imu_io::spec::{InitSpec, RunSpec};
use numpy::ndarray::Array1;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Base class of the streaming filters (`drift.Madgwick`, `drift.Mahony`,
/// `drift.Integrator`, `drift.Pipeline`).
///
/// Quaternions are [w, x, y, z], sensor -> earth frame (the `frame` given at construction);
/// NaN until the filter has started (FQA start awaiting a usable accelerometer).
#[pyclass(subclass, module = "drift")]
pub struct Filter {
    p: Pipeline<f64>,
    /// What the pipeline was built from (its samples are made by [`RunSpec::sample`]).
    spec: RunSpec,
    class: &'static str,
    frame: EarthFrame,
    fs: Option<f64>,
    started: bool,
}

/// A saved filter state (opaque; assign it to `Filter.state` to resume a run).
#[pyclass(frozen, module = "drift")]
pub struct FilterState {
    s: PipelineState<f64>,
    q: UnitQuaternion<f64>,
    class: &'static str,
    frame: EarthFrame,
    started: bool,
}

#[pymethods]
impl FilterState {
    /// The class name of the filter this state belongs to, e.g. "Madgwick".
    #[getter]
    fn filter(&self) -> &'static str {
        self.class
    }
    /// The orientation in this state, (4,) float64 [w, x, y, z], sensor -> earth frame
    /// (NaN before the start).
    #[getter]
    fn quaternion<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(row(self.started, &self.q, self.frame).to_vec()).into_pyarray(py)
    }
    fn __repr__(&self) -> String {
        format!("FilterState(filter={:?}, quaternion={:?})", self.class, row(self.started, &self.q, self.frame))
    }
}

/// One output row: the orientation in `frame`, or NaN before the start.
fn row(started: bool, q: &UnitQuaternion<f64>, frame: EarthFrame) -> [f64; 4] {
    if started {
        crate::run::row(&wxyz(q), frame)
    } else {
        MISSING
    }
}

impl Filter {
    fn base(spec: RunSpec, class: &'static str, frame: EarthFrame, fs: Option<f64>) -> PyResult<Self> {
        let p = spec.pipeline().map_err(|e| value_error(e.to_string()))?;
        let fs = fs.map(convert::check_fs).transpose()?;
        Ok(Self { p, spec, class, frame, fs, started: false })
    }

    /// One sample from Python's (3,) arrays, as the spec sees it (acc zero when None).
    fn one_sample(
        &self,
        gyr: &Bound<'_, PyAny>,
        acc: Option<&Bound<'_, PyAny>>,
        mag: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Sample<f64>> {
        let g = convert::vector::<3>("gyr", gyr)?;
        let a = convert::given(acc).map(|a| convert::vector::<3>("acc", a)).transpose()?;
        let m = convert::given(mag).map(|m| convert::vector::<3>("mag", m)).transpose()?;
        Ok(self.spec.sample(g, a.unwrap_or([0.0; 3]), m))
    }
}

fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

#[pymethods]
impl Filter {
    /// One sample: gyr (3,) rad/s, acc (3,) m/s^2 or None, mag (3,) uT or None, dt in s
    /// (default 1/fs from the constructor). Returns the orientation after it, a (4,) float64
    /// array [w, x, y, z], sensor -> earth frame.
    #[pyo3(signature = (gyr, acc=None, mag=None, dt=None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        gyr: &Bound<'py, PyAny>,
        acc: Option<&Bound<'py, PyAny>>,
        mag: Option<&Bound<'py, PyAny>>,
        dt: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dt = match (dt, self.fs) {
            (Some(dt), _) => {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(value_error(format!("dt: expected a finite time step > 0 s, got {dt}")));
                }
                dt
            }
            (None, Some(fs)) => 1.0 / fs,
            (None, None) => {
                return Err(value_error("dt: expected a time step in s (or construct the filter with fs=)"))
            }
        };
        let s = self.one_sample(gyr, acc, mag)?;
        let st = self.p.update(&s, dt);
        self.started = self.started || st.starts();
        Ok(self.quaternion(py))
    }

    /// A block of samples: gyr/acc/mag (N, 3), time from fs= (Hz, default the constructor's)
    /// or t= (timestamps, s). Continues from the current state. Returns an (N, 4) float64
    /// array of quaternions [w, x, y, z], sensor -> earth frame, one after each sample.
    #[pyo3(signature = (gyr, acc=None, mag=None, *, fs=None, t=None))]
    fn update_batch<'py>(
        &mut self,
        py: Python<'py>,
        gyr: &Bound<'py, PyAny>,
        acc: Option<&Bound<'py, PyAny>>,
        mag: Option<&Bound<'py, PyAny>>,
        fs: Option<f64>,
        t: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let inputs = convert::Inputs::new(gyr, acc, mag)?;
        let fs = if convert::given(t).is_some() { fs } else { fs.or(self.fs) };
        let steps: Steps = convert::steps(inputs.len(), fs, t)?;
        let b = inputs.batch();
        let (p, spec, frame, started) = (&mut self.p, &self.spec, self.frame, &mut self.started);
        Ok(convert::fill_rows(py, b.len(), 4, |out| {
            let mut on = *started;
            for (i, o) in out.chunks_exact_mut(4).enumerate() {
                let (g, a, m) = b.row(i);
                let st = p.update(&spec.sample(g, a, m), steps.at(i));
                on = on || st.starts();
                o.copy_from_slice(&row(on, &p.quaternion(), frame));
            }
            *started = on;
        }))
    }

    /// The current orientation, a (4,) float64 array [w, x, y, z], sensor -> earth frame
    /// (NaN before the start).
    #[getter]
    fn quaternion<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        Array1::from(row(self.started, &self.p.quaternion(), self.frame).to_vec()).into_pyarray(py)
    }

    /// A copy of the whole state (filter and compensation stage); assign it back to
    /// resume from it.
    #[getter]
    fn get_state(&self) -> FilterState {
        FilterState {
            s: self.p.state(),
            q: self.p.quaternion(),
            class: self.class,
            frame: self.frame,
            started: self.started,
        }
    }

    #[setter]
    fn set_state(&mut self, state: PyRef<'_, FilterState>) -> PyResult<()> {
        let wrong = || {
            value_error(format!(
                "state: expected a state of a {} filter, got one of a {} filter",
                self.class, state.class
            ))
        };
        if state.class != self.class {
            return Err(wrong());
        }
        match self.p.set_state(state.s) {
            Ok(()) => {}
            Err(StateError::WrongKind) => return Err(wrong()),
            Err(e) => return Err(value_error(format!("state: {e}"))),
        }
        self.started = state.started;
        Ok(())
    }

    /// Back to the start given at construction (counters cleared).
    fn reset(&mut self) {
        self.p.reset();
        self.started = false;
    }

    /// Step counters since the last reset: updates, skipped, gyro_only, mag_degraded; for
    /// the adaptive filter clipping (a dict: gyro_samples, gyro_intervals, acc_samples,
    /// acc_intervals, bridge_switches); with a compensation mode also at_rest, category, b
    /// (1/s, per axis), bias (rad/s or None), correction (rad/s), rest_phases, switches.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = self.p.diagnostics();
        let out = PyDict::new(py);
        out.set_item("updates", d.filter.updates)?;
        out.set_item("skipped", d.filter.skipped)?;
        out.set_item("gyro_only", d.filter.gyro_only)?;
        out.set_item("mag_degraded", d.filter.mag_degraded)?;
        if let Some(c) = convert::clipping(py, &d)? {
            out.set_item("clipping", c)?;
        }
        if self.p.config().mode != CompensationMode::None {
            out.set_item("at_rest", d.at_rest)?;
            out.set_item("category", d.category.map(|c| c.name()))?;
            out.set_item("b", vec3(&d.b))?;
            out.set_item("bias", d.bias.as_ref().map(vec3))?;
            out.set_item("correction", vec3(&d.correction))?;
            out.set_item("rest_phases", d.rest_phases)?;
            out.set_item("switches", d.switches)?;
        }
        Ok(out)
    }

    /// The gains in use, by their keyword names (beta; kp, ki; none for GI).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let out = PyDict::new(py);
        for (k, v) in gains(&self.p.config().filter) {
            out.set_item(k, v)?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        let cfg = self.p.config();
        let mut p: Vec<String> = gains(&cfg.filter).iter().map(|(k, v)| format!("{k}={v}")).collect();
        if self.class == "Pipeline" {
            p.insert(0, format!("filter='{}'", cfg.filter.kind().name()));
            p.insert(1, format!("compensation='{}'", cfg.mode.name()));
        }
        format!("{}({})", self.class, p.join(", "))
    }
}

fn gains(f: &FilterParams<f64>) -> Vec<(&'static str, f64)> {
    match f {
        FilterParams::Gi(_) => vec![],
        FilterParams::Madgwick(p) => vec![("beta", p.beta)],
        FilterParams::Mahony(p) => vec![("kp", p.kp), ("ki", p.ki)],
        FilterParams::Kalman(p) => vec![
            ("wk", p.wk),
            ("tau", p.tau),
            ("gyro_var", p.gyro_var),
            ("quat_var", p.quat_var),
            ("init_var", p.init_var),
        ],
        FilterParams::Adaptive(p) => vec![("tau_acc", p.tau_acc), ("tau_mag", p.tau_mag)],
    }
}

/// Streaming gyroscope integration (Brock & Ohgi 2016, eq. 1-2). Quaternions [w, x, y, z].
#[pyclass(extends = Filter, module = "drift")]
pub struct Integrator;

#[pymethods]
impl Integrator {
    #[new]
    #[pyo3(signature = (*, fs=None, init=None, frame="enu", integrator="euler", use_mag=true))]
    fn new(
        fs: Option<f64>,
        init: Option<&Bound<'_, PyAny>>,
        frame: &str,
        integrator: &str,
        use_mag: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let frame = convert::frame(frame)?;
        let init = match convert::given(init) {
            None => InitSpec::Identity,
            i => convert::init(i, frame)?,
        };
        let spec = RunSpec { integrator: Some(integrator.into()), init, use_mag, ..RunSpec::new("gi") };
        let base = Filter::base(spec, "Integrator", frame, fs)?;
        Ok(PyClassInitializer::from(base).add_subclass(Integrator))
    }
}

/// Streaming Madgwick filter (CF1; Madgwick et al. 2011). Quaternions [w, x, y, z].
#[pyclass(extends = Filter, module = "drift")]
pub struct Madgwick;

#[pymethods]
impl Madgwick {
    #[new]
    #[pyo3(signature = (*, beta=None, preset=None, fs=None, init=None, frame="enu", use_mag=true))]
    fn new(
        beta: Option<f64>,
        preset: Option<&str>,
        fs: Option<f64>,
        init: Option<&Bound<'_, PyAny>>,
        frame: &str,
        use_mag: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let frame = convert::frame(frame)?;
        let init = convert::init(init, frame)?;
        let spec = RunSpec { beta, preset: preset.map(Into::into), init, use_mag, ..RunSpec::new("madgwick") };
        let base = Filter::base(spec, "Madgwick", frame, fs)?;
        Ok(PyClassInitializer::from(base).add_subclass(Madgwick))
    }
}

/// Streaming Mahony filter (CF2; Mahony et al. 2008). Quaternions [w, x, y, z].
#[pyclass(extends = Filter, module = "drift")]
pub struct Mahony;

#[pymethods]
impl Mahony {
    #[new]
    #[pyo3(signature = (*, kp=None, ki=None, preset=None, fs=None, init=None, frame="enu", use_mag=true))]
    fn new(
        kp: Option<f64>,
        ki: Option<f64>,
        preset: Option<&str>,
        fs: Option<f64>,
        init: Option<&Bound<'_, PyAny>>,
        frame: &str,
        use_mag: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let frame = convert::frame(frame)?;
        let init = convert::init(init, frame)?;
        let spec = RunSpec { kp, ki, preset: preset.map(Into::into), init, use_mag, ..RunSpec::new("mahony") };
        let base = Filter::base(spec, "Mahony", frame, fs)?;
        Ok(PyClassInitializer::from(base).add_subclass(Mahony))
    }
}

/// Streaming compensation stage + filter: drift-core's pipeline, configured with the same
/// names as `drift.estimate` and the CLI. A streaming "auto" classifies the take so far
/// (`drift.estimate` classifies the whole take first). Quaternions [w, x, y, z].
#[pyclass(extends = Filter, module = "drift", name = "Pipeline")]
pub struct PipelineFilter;

#[pymethods]
impl PipelineFilter {
    #[new]
    #[pyo3(signature = (filter="madgwick", compensation="none", *, fs=None, preset=None, beta=None, kp=None, ki=None, wk=None, b=None, category=None, init=None, frame="enu", use_mag=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        filter: &str,
        compensation: &str,
        fs: Option<f64>,
        preset: Option<&str>,
        beta: Option<f64>,
        kp: Option<f64>,
        ki: Option<f64>,
        wk: Option<f64>,
        b: Option<f64>,
        category: Option<&str>,
        init: Option<&Bound<'_, PyAny>>,
        frame: &str,
        use_mag: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let frame = convert::frame(frame)?;
        let init = convert::init(init, frame)?;
        let spec = RunSpec {
            compensation: compensation.into(),
            preset: preset.map(Into::into),
            beta,
            kp,
            ki,
            wk,
            b,
            category: category.map(Into::into),
            init,
            use_mag,
            ..RunSpec::new(filter)
        };
        let base = Filter::base(spec, "Pipeline", frame, fs)?;
        Ok(PyClassInitializer::from(base).add_subclass(PipelineFilter))
    }
}

/// Streaming quaternion Kalman filter (KF; Yun & Bachmann 2006). Quaternions [w, x, y, z].
#[pyclass(extends = Filter, module = "drift")]
pub struct Kalman;

#[pymethods]
impl Kalman {
    #[new]
    #[pyo3(signature = (*, wk=None, preset=None, tau=None, gyro_var=None, quat_var=None, init_var=None, gn_iters=None, fs=None, init=None, frame="enu", use_mag=true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        wk: Option<f64>,
        preset: Option<&str>,
        tau: Option<f64>,
        gyro_var: Option<f64>,
        quat_var: Option<f64>,
        init_var: Option<f64>,
        gn_iters: Option<u8>,
        fs: Option<f64>,
        init: Option<&Bound<'_, PyAny>>,
        frame: &str,
        use_mag: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let frame = convert::frame(frame)?;
        let init = convert::init(init, frame)?;
        let spec = RunSpec {
            wk,
            preset: preset.map(Into::into),
            tau,
            gyro_var,
            quat_var,
            init_var,
            gn_iters,
            init,
            use_mag,
            ..RunSpec::new("kalman")
        };
        let base = Filter::base(spec, "Kalman", frame, fs)?;
        Ok(PyClassInitializer::from(base).add_subclass(Kalman))
    }
}

/// Streaming adaptive filter of drift-core (inclination and heading corrections with rest
/// and in-motion gyro-offset estimation; its own defaults). Quaternions [w, x, y, z].
#[pyclass(extends = Filter, module = "drift")]
pub struct Adaptive;

#[pymethods]
impl Adaptive {
    #[new]
    #[pyo3(signature = (*, fs=None, init=None, frame="enu", use_mag=true))]
    fn new(
        fs: Option<f64>,
        init: Option<&Bound<'_, PyAny>>,
        frame: &str,
        use_mag: bool,
    ) -> PyResult<PyClassInitializer<Self>> {
        let frame = convert::frame(frame)?;
        let init = convert::init(init, frame)?;
        let spec = RunSpec { init, use_mag, ..RunSpec::new("adaptive") };
        let base = Filter::base(spec, "Adaptive", frame, fs)?;
        Ok(PyClassInitializer::from(base).add_subclass(Adaptive))
    }
}
