//! Whole-array functions: `(N, 3)` in, `(N, 4)` float64 quaternions `[w, x, y, z]` out.
//! Each one turns its keywords into imu-io's [`RunSpec`] (the CLI's flags are the same
//! words) and runs it with [`crate::run::run_batch`].

use crate::convert::{self, value_error};
use crate::run::{plain_batch, run_batch};
use imu_io::spec::{InitSpec, RunSpec};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// GI: gyroscope integration (Brock & Ohgi 2016, eq. 1-2).
///
/// integrator: "euler" (the paper's, default) or "exact". init defaults to "fqa" when acc
/// is given, "identity" otherwise. use_mag=False ignores mag (only the FQA start uses it).
/// Returns an (N, 4) float64 array of quaternions [w, x, y, z], sensor -> earth frame
/// (rows before an FQA start are NaN).
#[pyfunction]
#[pyo3(signature = (gyr, acc=None, mag=None, *, fs=None, t=None, init=None, frame="enu", integrator="euler", use_mag=true))]
#[allow(clippy::too_many_arguments)]
pub fn integrate<'py>(
    py: Python<'py>,
    gyr: &Bound<'py, PyAny>,
    acc: Option<&Bound<'py, PyAny>>,
    mag: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    t: Option<&Bound<'py, PyAny>>,
    init: Option<&Bound<'py, PyAny>>,
    frame: &str,
    integrator: &str,
    use_mag: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let frame = convert::frame(frame)?;
    let has_acc = convert::given(acc).is_some();
    let init = match convert::given(init) {
        None if !has_acc => InitSpec::Identity,
        i => convert::init(i, frame)?,
    };
    if init == InitSpec::Fqa && !has_acc {
        return Err(value_error(
            "init='fqa' needs acc (the start comes from the accelerometer); pass acc or init='identity'",
        ));
    }
    let spec = RunSpec { integrator: Some(integrator.into()), init, use_mag, ..RunSpec::new("gi") };
    spec.check().map_err(|e| value_error(e.to_string()))?;
    let inputs = convert::Inputs::new(gyr, acc, mag)?;
    let time = convert::time(inputs.len(), fs, t)?;
    plain_batch(py, &spec, &inputs, &time, frame)
}

/// CF1, Madgwick's gradient-descent filter (Madgwick, Harrison & Vaidyanathan 2011),
/// MARG when mag is given and usable (and use_mag is true), IMU-only otherwise.
///
/// gyr (N, 3) rad/s, acc (N, 3) m/s^2, mag (N, 3) uT or None; fs= (Hz) or t= (s).
/// beta (rad/s) overrides the preset's ("strong" 0.4, "medium" 0.15, "weak" 0.05 = default).
/// Returns an (N, 4) float64 array of quaternions [w, x, y, z], sensor -> earth frame
/// (rows before an FQA start are NaN).
#[pyfunction]
#[pyo3(signature = (gyr, acc, mag=None, *, fs=None, t=None, beta=None, preset=None, init=None, frame="enu", use_mag=true))]
#[allow(clippy::too_many_arguments)]
pub fn madgwick<'py>(
    py: Python<'py>,
    gyr: &Bound<'py, PyAny>,
    acc: &Bound<'py, PyAny>,
    mag: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    t: Option<&Bound<'py, PyAny>>,
    beta: Option<f64>,
    preset: Option<&str>,
    init: Option<&Bound<'py, PyAny>>,
    frame: &str,
    use_mag: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let frame = convert::frame(frame)?;
    let init = convert::init(init, frame)?;
    let spec = RunSpec { beta, preset: preset.map(Into::into), init, use_mag, ..RunSpec::new("madgwick") };
    run_plain(py, &spec, gyr, Some(acc), mag, fs, t, frame)
}

/// CF2, Mahony's explicit complementary filter (Mahony, Hamel & Pflimlin 2008), MARG when
/// mag is given and usable (and use_mag is true), IMU-only otherwise.
///
/// gyr (N, 3) rad/s, acc (N, 3) m/s^2, mag (N, 3) uT or None; fs= (Hz) or t= (s).
/// kp (1/s) and ki (1/s^2) override the preset's ("strong" 1.0/0.01, "medium" 0.6/0.01,
/// "weak" 0.2/0.01 = default).
/// Returns an (N, 4) float64 array of quaternions [w, x, y, z], sensor -> earth frame
/// (rows before an FQA start are NaN).
#[pyfunction]
#[pyo3(signature = (gyr, acc, mag=None, *, fs=None, t=None, kp=None, ki=None, preset=None, init=None, frame="enu", use_mag=true))]
#[allow(clippy::too_many_arguments)]
pub fn mahony<'py>(
    py: Python<'py>,
    gyr: &Bound<'py, PyAny>,
    acc: &Bound<'py, PyAny>,
    mag: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    t: Option<&Bound<'py, PyAny>>,
    kp: Option<f64>,
    ki: Option<f64>,
    preset: Option<&str>,
    init: Option<&Bound<'py, PyAny>>,
    frame: &str,
    use_mag: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let frame = convert::frame(frame)?;
    let init = convert::init(init, frame)?;
    let spec = RunSpec { kp, ki, preset: preset.map(Into::into), init, use_mag, ..RunSpec::new("mahony") };
    run_plain(py, &spec, gyr, Some(acc), mag, fs, t, frame)
}

/// A plain filter's batch: the spec checked first (its errors before the arrays'), then run.
#[allow(clippy::too_many_arguments)]
fn run_plain<'py>(
    py: Python<'py>,
    spec: &RunSpec,
    gyr: &Bound<'py, PyAny>,
    acc: Option<&Bound<'py, PyAny>>,
    mag: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    t: Option<&Bound<'py, PyAny>>,
    frame: drift_core::EarthFrame,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    spec.check().map_err(|e| value_error(e.to_string()))?;
    let inputs = convert::Inputs::new(gyr, acc, mag)?;
    let time = convert::time(inputs.len(), fs, t)?;
    plain_batch(py, spec, &inputs, &time, frame)
}

/// The whole chain of the paper (Brock & Ohgi 2016 §6.2): drift compensation in front of a
/// fusion filter, chosen by name exactly as the CLI (`drift-eval run`) chooses them (both
/// build the same spec and run it with the same run-a-take).
///
/// filter: "gi", "madgwick", "mahony", "kalman", "adaptive" (drift-core's pipeline names).
/// compensation: "none", "fixed" (b, default 0.0135 1/s), "category" (category= "L1" …
/// "H2"; b replaces its bias rate, and is applied even in H2, which the paper leaves
/// uncompensated without b), "auto" (the rest offset, then the leak toward the motion's
/// centre on the axes where the data show the attitude keeps returning; docs/compensator.md
/// §5), "online" (the same, streaming), "rest" (rest-phase gyro offset only).
/// Gains: preset, beta, kp, ki, wk as in drift.madgwick / drift.mahony / drift.kalman.
/// offline=True: the adaptive filter's whole-take entry point (offsets from every rest
/// phase, forward and backward passes blended; the CLI's --offline), filter="adaptive" and
/// compensation="none" only. use_mag=False: mag is ignored, the take runs 6D (the CLI's
/// --no-mag). gyro_range (°/s) and acc_range (g): the sensor's full scales for the
/// adaptive filter's saturation stage (the CLI's --gyro-range / --acc-range); None: the
/// rails are learned from the data.
///
/// Returns an (N, 4) float64 array of quaternions [w, x, y, z], sensor -> earth frame
/// (rows before an FQA start are NaN); with report=True, (q, report) where report is a
/// dict: n, filter, compensation, category, rest_found, mag_used, diagnostics, the first
/// pass ("survey") when the mode ran one, and bias ((N, 3) rad/s, the adaptive filter's
/// gyro-offset estimate after each sample; None for the other filters).
#[pyfunction]
#[pyo3(signature = (gyr, acc, mag=None, *, fs=None, t=None, filter="madgwick", compensation="none", preset=None, beta=None, kp=None, ki=None, wk=None, b=None, category=None, init=None, frame="enu", report=false, offline=false, use_mag=true, gyro_range=None, acc_range=None))]
#[allow(clippy::too_many_arguments)]
pub fn estimate<'py>(
    py: Python<'py>,
    gyr: &Bound<'py, PyAny>,
    acc: &Bound<'py, PyAny>,
    mag: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    t: Option<&Bound<'py, PyAny>>,
    filter: &str,
    compensation: &str,
    preset: Option<&str>,
    beta: Option<f64>,
    kp: Option<f64>,
    ki: Option<f64>,
    wk: Option<f64>,
    b: Option<f64>,
    category: Option<&str>,
    init: Option<&Bound<'py, PyAny>>,
    frame: &str,
    report: bool,
    offline: bool,
    use_mag: bool,
    gyro_range: Option<f64>,
    acc_range: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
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
        offline,
        use_mag,
        gyro_range,
        acc_range,
        ..RunSpec::new(filter)
    };
    spec.check().map_err(|e| value_error(e.to_string()))?;
    let inputs = convert::Inputs::new(gyr, Some(acc), mag)?;
    let time = convert::time(inputs.len(), fs, t)?;
    let (q, est) = run_batch(py, &spec, &inputs, &time, frame)?;
    if !report {
        return Ok(q.into_any());
    }
    let d = PyDict::new(py);
    d.set_item("n", est.q.len())?;
    d.set_item("filter", spec.kind().map_err(|e| value_error(e.to_string()))?.name())?;
    d.set_item("compensation", spec.compensation.trim().to_ascii_lowercase())?;
    d.set_item("category", est.category().map(|c| c.name()))?;
    d.set_item("rest_found", est.rest_phases() > 0)?;
    d.set_item("mag_used", est.mag_used)?;
    let diag = est.diagnostics;
    let dd = PyDict::new(py);
    dd.set_item("updates", diag.filter.updates)?;
    dd.set_item("skipped", diag.filter.skipped)?;
    dd.set_item("gyro_only", diag.filter.gyro_only)?;
    dd.set_item("mag_degraded", diag.filter.mag_degraded)?;
    dd.set_item("rest_phases", diag.rest_phases)?;
    dd.set_item("switches", diag.switches)?;
    dd.set_item("b", [diag.b.x, diag.b.y, diag.b.z])?;
    dd.set_item("bias", diag.bias.map(|v| [v.x, v.y, v.z]))?;
    dd.set_item("correction", [diag.correction.x, diag.correction.y, diag.correction.z])?;
    if let Some(c) = convert::clipping(py, &diag)? {
        dd.set_item("clipping", c)?;
    }
    d.set_item("diagnostics", dd)?;
    match est.survey {
        Some(s) => {
            let sd = PyDict::new(py);
            sd.set_item("stats", crate::motion::stats_dict(py, &s.stats)?)?;
            sd.set_item("first_rest_bias", s.first_rest_bias.map(|v| [v.x, v.y, v.z]))?;
            sd.set_item("rest_phases", s.rest_phases)?;
            sd.set_item("rest_samples", s.rest_samples)?;
            d.set_item("survey", sd)?;
        }
        None => d.set_item("survey", py.None())?,
    }
    let bias = est.bias.as_ref().map(|b| {
        convert::fill_rows(py, b.len(), 3, |out| {
            for (o, v) in out.chunks_exact_mut(3).zip(b) {
                o.copy_from_slice(v);
            }
        })
    });
    d.set_item("bias", bias)?;
    Ok(pyo3::types::PyTuple::new(py, [q.into_any(), d.into_any()])?.into_any())
}

/// KF, the quaternion Kalman filter of Yun & Bachmann (2006), in ENU: state [w; q] with a
/// Gauss-Markov rate model; measurement quaternion from accelerometer and magnetometer by
/// Gauss-Newton (IMU-only without mag, or with use_mag=False).
///
/// gyr (N, 3) rad/s, acc (N, 3) m/s^2, mag (N, 3) uT or None; fs= (Hz) or t= (s).
/// wk (rad^2/s, the orientation's process noise) overrides the preset's ("strong" 0.07,
/// "medium" 0.04, "weak" 0.01 = default); tau (s, default 0.5), gyro_var ((rad/s)^2 per
/// sample, default 3e-6), quat_var (rad^2*s, default 0.02), init_var (rad^2, default 1e-2),
/// gn_iters (default 3) as drift-core's KalmanParams documents them (the adaptive-noise
/// settings keep their defaults).
/// Returns an (N, 4) float64 array of quaternions [w, x, y, z], sensor -> earth frame
/// (rows before an FQA start are NaN).
#[pyfunction]
#[pyo3(signature = (gyr, acc, mag=None, *, fs=None, t=None, wk=None, preset=None, tau=None, gyro_var=None, quat_var=None, init_var=None, gn_iters=None, init=None, frame="enu", use_mag=true))]
#[allow(clippy::too_many_arguments)]
pub fn kalman<'py>(
    py: Python<'py>,
    gyr: &Bound<'py, PyAny>,
    acc: &Bound<'py, PyAny>,
    mag: Option<&Bound<'py, PyAny>>,
    fs: Option<f64>,
    t: Option<&Bound<'py, PyAny>>,
    wk: Option<f64>,
    preset: Option<&str>,
    tau: Option<f64>,
    gyro_var: Option<f64>,
    quat_var: Option<f64>,
    init_var: Option<f64>,
    gn_iters: Option<u8>,
    init: Option<&Bound<'py, PyAny>>,
    frame: &str,
    use_mag: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
    run_plain(py, &spec, gyr, Some(acc), mag, fs, t, frame)
}

/// Static attitude per sample by the Factored Quaternion Algorithm (Yun, Bachmann &
/// McGhee 2008) in ENU: inclination from acc, heading from mag when given and usable (and
/// use_mag is true; else azimuth 0).
///
/// acc (N, 3) m/s^2, mag (N, 3) uT or None. Returns an (N, 4) float64 array of quaternions
/// [w, x, y, z], sensor -> earth frame; NaN rows where acc cannot be normalised.
#[pyfunction]
#[pyo3(signature = (acc, mag=None, *, frame="enu", use_mag=true))]
pub fn fqa<'py>(
    py: Python<'py>,
    acc: &Bound<'py, PyAny>,
    mag: Option<&Bound<'py, PyAny>>,
    frame: &str,
    use_mag: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let frame = convert::frame(frame)?;
    // acc plays the gyr slot of Inputs (any (N, 3)); mag must match it.
    let inputs = convert::Inputs::new(acc, None, mag)?;
    let b = inputs.batch();
    // The spec's rule for the magnetometer (use_mag=False: a 6D sample).
    let spec = RunSpec { use_mag, ..RunSpec::new("gi") };
    Ok(convert::fill_rows(py, b.len(), 4, |out| {
        for (i, o) in out.chunks_exact_mut(4).enumerate() {
            let (a, _, m) = b.row(i);
            let s = spec.sample([0.0; 3], a, m);
            // An unusable mag (zero, non-finite, parallel to acc) gives azimuth 0 in the FQA.
            let q = drift_core::advanced::fqa(&s.acc, s.mag.as_ref());
            o.copy_from_slice(&match q {
                Some(q) => crate::run::row(&convert::wxyz(&q), frame),
                None => imu_io::run::MISSING,
            });
        }
    }))
}
