//! Conversions at the Python edge: array-likes in (borrowed as imu-io's [`Columns`] where
//! they are C-contiguous float64), keywords into imu-io's [`RunSpec`] fields, `(N, 4)`
//! float64 quaternion arrays `[w, x, y, z]` out. Every user mistake is a `ValueError` that
//! says what was expected.

use drift_core::advanced::Rows as CoreRows;
use drift_core::nalgebra::{Quaternion, UnitQuaternion};
use drift_core::{Dt, EarthFrame};
use imu_io::run::{Columns, RunTakeError};
use imu_io::spec::InitSpec;
use imu_io::StepsError;
use numpy::{AllowTypeChange, PyArray2, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A `ValueError` with `msg`.
pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().qualname().map(|s| s.to_string()).unwrap_or_else(|_| "?".into())
}

fn shape_str(shape: &[usize]) -> String {
    match shape {
        [a] => format!("({a},)"),
        _ => format!("({})", shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Any array-like as a float64 array view (lists, tuples, float32, int, non-contiguous).
fn as_f64<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<PyArrayLikeDyn<'py, f64, AllowTypeChange>> {
    obj.extract::<PyArrayLikeDyn<'py, f64, AllowTypeChange>>().map_err(|e| {
        value_error(format!("{name}: expected an array-like of real numbers, got {} ({e})", type_name(obj)))
    })
}

/// A `(K,)` array-like (one vector).
pub fn vector<const K: usize>(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<[f64; K]> {
    let a = as_f64(name, obj)?;
    let v = a.as_array();
    if v.shape() != [K] {
        return Err(value_error(format!(
            "{name}: expected an array of shape ({K},), got shape {}",
            shape_str(v.shape())
        )));
    }
    Ok(core::array::from_fn(|k| v[[k]]))
}

/// An `(N,)` array-like.
pub fn column(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let a = as_f64(name, obj)?;
    let v = a.as_array();
    if v.ndim() != 1 {
        return Err(value_error(format!(
            "{name}: expected an array of shape (N,), got shape {}",
            shape_str(v.shape())
        )));
    }
    Ok(v.iter().copied().collect())
}

/// `None` or a Python `None` becomes `None`.
pub fn given<'a, 'py>(obj: Option<&'a Bound<'py, PyAny>>) -> Option<&'a Bound<'py, PyAny>> {
    obj.filter(|o| !o.is_none())
}

/// An `(N, K)` float64 input kept as one row-major buffer: borrowed from numpy when it is
/// C-contiguous float64 already, else copied once.
pub struct Rows<'py, const K: usize> {
    arr: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    owned: Option<Vec<f64>>,
}

impl<'py, const K: usize> Rows<'py, K> {
    /// Checks the shape `(N, K)` of `obj` (named `name` in errors).
    pub fn new(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Self> {
        let arr = as_f64(name, obj)?;
        let shape = arr.as_array().shape().to_vec();
        if shape.len() != 2 || shape[1] != K {
            return Err(value_error(format!(
                "{name}: expected an array of shape (N, {K}), got shape {}",
                shape_str(&shape)
            )));
        }
        // ndarray's `to_slice` is `Some` only for row-major (C) layout; numpy's `as_slice`
        // would also accept Fortran order, whose buffer is column-major.
        let owned = match arr.as_array().to_slice() {
            Some(_) => None,
            None => Some(arr.as_array().iter().copied().collect()),
        };
        Ok(Self { arr, owned })
    }

    /// The row-major values, `K` per row.
    pub fn flat(&self) -> &[f64] {
        match &self.owned {
            Some(v) => v,
            None => self.arr.as_array().to_slice().expect("checked row-major in new"),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.flat().len() / K
    }
}

/// The inputs of one batch call, checked to be the same length.
pub struct Inputs<'py> {
    gyr: Rows<'py, 3>,
    acc: Option<Rows<'py, 3>>,
    mag: Option<Rows<'py, 3>>,
}

impl<'py> Inputs<'py> {
    /// gyr (N, 3), and acc, mag (N, 3) when given (`None` or Python `None` when not).
    pub fn new(
        gyr: &Bound<'py, PyAny>,
        acc: Option<&Bound<'py, PyAny>>,
        mag: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Self> {
        let gyr = Rows::new("gyr", gyr)?;
        let acc = given(acc).map(|a| Rows::new("acc", a)).transpose()?;
        let mag = given(mag).map(|m| Rows::new("mag", m)).transpose()?;
        for (name, r) in [("acc", &acc), ("mag", &mag)] {
            if let Some(r) = r {
                if r.len() != gyr.len() {
                    return Err(value_error(format!("{name}: expected {} rows like gyr, got {}", gyr.len(), r.len())));
                }
            }
        }
        Ok(Self { gyr, acc, mag })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.gyr.len()
    }

    /// A view that can cross `py.detach` (plain slices).
    pub fn batch(&self) -> Batch<'_> {
        Batch { gyr: self.gyr.flat(), acc: self.acc.as_ref().map(Rows::flat), mag: self.mag.as_ref().map(Rows::flat) }
    }
}

/// Plain-slice view of the inputs (row-major, 3 per row), usable without the GIL.
#[derive(Clone, Copy)]
pub struct Batch<'a> {
    gyr: &'a [f64],
    acc: Option<&'a [f64]>,
    mag: Option<&'a [f64]>,
}

#[inline(always)]
fn v3(s: &[f64], i: usize) -> [f64; 3] {
    [s[3 * i], s[3 * i + 1], s[3 * i + 2]]
}

impl<'a> Batch<'a> {
    /// Number of samples.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.gyr.len() / 3
    }

    /// Row `i`: gyr, acc (zero when not given, so filters run gyro-only), mag.
    #[inline(always)]
    pub fn row(&self, i: usize) -> ([f64; 3], [f64; 3], Option<[f64; 3]>) {
        (v3(self.gyr, i), self.acc.map_or([0.0; 3], |a| v3(a, i)), self.mag.map(|m| v3(m, i)))
    }

    /// The inputs as drift-core's row slices (`advanced::run_rows`), without a copy.
    pub fn rows(&self) -> CoreRows<'a, f64> {
        let rows = |s: &'a [f64]| s.as_chunks::<3>().0;
        CoreRows { gyr: rows(self.gyr), acc: self.acc.map(rows), mag: self.mag.map(rows) }
    }

    /// The rows as imu-io's borrowed columns (no copy), timestamps `t` when given.
    pub fn columns(&self, t: Option<&'a [f64]>) -> Columns<'a> {
        let rows = |s: &'a [f64]| s.as_chunks::<3>().0;
        Columns { t_s: t, gyr: rows(self.gyr), acc: self.acc.map(rows), mag: self.mag.map(rows), gt: None }
    }
}

/// Time steps of a batch: one fixed step from `fs`, or one per sample from timestamps.
#[derive(Clone, Debug)]
pub enum Steps {
    /// Every step is this many seconds.
    Fixed(f64),
    /// `dt[i]` precedes sample `i`; `dt[0]` is the median step.
    Varying(Vec<f64>),
}

impl Steps {
    /// The steps as drift-core's `Dt`.
    pub fn dt(&self) -> Dt<'_, f64> {
        match self {
            Steps::Fixed(d) => Dt::Fixed(*d),
            Steps::Varying(d) => Dt::PerSample(d),
        }
    }

    /// The step before sample `i`.
    #[inline(always)]
    pub fn at(&self, i: usize) -> f64 {
        match self {
            Steps::Fixed(dt) => *dt,
            Steps::Varying(d) => d[i],
        }
    }
}

/// Checks a sample rate in Hz.
pub fn check_fs(fs: f64) -> PyResult<f64> {
    if fs.is_finite() && fs > 0.0 {
        Ok(fs)
    } else {
        Err(value_error(format!("fs: expected a finite sample rate > 0 in Hz, got {fs}")))
    }
}

/// The time of a batch, `fs` (Hz: the spec's rate) or `t` (timestamps, s, one per sample),
/// checked for shape; the steps themselves are imu-io's rule.
#[derive(Clone, Debug)]
pub struct Time {
    /// The sample rate, Hz.
    pub rate: Option<f64>,
    /// The timestamps, s.
    pub t: Option<Vec<f64>>,
}

/// `fs` (Hz) or `t` (timestamps, s, one per sample): exactly one of them.
pub fn time(n: usize, fs: Option<f64>, t: Option<&Bound<'_, PyAny>>) -> PyResult<Time> {
    match (fs, given(t)) {
        (Some(fs), None) => Ok(Time { rate: Some(check_fs(fs)?), t: None }),
        (None, Some(t)) => {
            let t = column("t", t)?;
            if t.len() != n {
                return Err(value_error(format!("t: expected {n} timestamps like gyr, got {}", t.len())));
            }
            Ok(Time { rate: None, t: Some(t) })
        }
        (Some(_), Some(_)) => Err(value_error("expected either fs or t, not both")),
        (None, None) => Err(value_error("expected fs= (sample rate, Hz) or t= (timestamps, s)")),
    }
}

/// The `ValueError` of a step rule refused by `t`.
fn steps_error(e: StepsError) -> PyErr {
    match e {
        StepsError::TooShort(_) => value_error("t: expected at least 2 timestamps (or pass fs)"),
        StepsError::BadRate(r) => value_error(format!("fs: expected a finite sample rate > 0 in Hz, got {r}")),
        _ => value_error("t: expected increasing timestamps in s (the median step is not > 0)"),
    }
}

impl Time {
    /// The steps (imu-io's rule: `1/fs`, or the time since the previous sample and the
    /// median step first).
    pub fn steps(&self) -> PyResult<Steps> {
        match (&self.rate, &self.t) {
            (Some(r), _) => Ok(Steps::Fixed(1.0 / r)),
            (None, Some(t)) => Ok(Steps::Varying(imu_io::take::steps(t, None).map_err(steps_error)?)),
            (None, None) => Err(value_error("expected fs= (sample rate, Hz) or t= (timestamps, s)")),
        }
    }
}

/// The `ValueError` of a failed run: the message names the keyword.
pub fn run_error(e: RunTakeError) -> PyErr {
    match e {
        RunTakeError::Steps(s) => steps_error(s),
        e => value_error(e.to_string()),
    }
}

/// `fs` (Hz) or `t` (timestamps, s, one per sample) as steps.
pub fn steps(n: usize, fs: Option<f64>, t: Option<&Bound<'_, PyAny>>) -> PyResult<Steps> {
    time(n, fs, t)?.steps()
}

/// The earth frame from its name: "enu" or "ned".
pub fn frame(name: &str) -> PyResult<EarthFrame> {
    imu_io::spec::frame(name).ok_or_else(|| value_error(format!("frame: expected 'enu' or 'ned', got '{name}'")))
}

/// A quaternion `[w, x, y, z]` from 4 numbers, normalised; it must have a finite non-zero norm.
pub fn quaternion(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<UnitQuaternion<f64>> {
    let q = vector::<4>(name, obj)?;
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if !(n.is_finite() && n > 1e-12) {
        return Err(value_error(format!(
            "{name}: expected a quaternion [w, x, y, z] with a finite non-zero norm, got {q:?}"
        )));
    }
    Ok(UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])))
}

/// The start: "fqa", "identity", or a quaternion `[w, x, y, z]` (sensor → `frame`), as the
/// spec's start (sensor → ENU).
pub fn init(obj: Option<&Bound<'_, PyAny>>, frame: EarthFrame) -> PyResult<InitSpec> {
    let Some(obj) = given(obj) else {
        return Ok(InitSpec::Fqa);
    };
    if let Ok(s) = obj.extract::<String>() {
        return match InitSpec::parse(&s) {
            Some(i @ (InitSpec::Fqa | InitSpec::Identity)) => Ok(i),
            _ => Err(value_error(format!("init: expected 'fqa', 'identity' or a quaternion [w, x, y, z], got '{s}'"))),
        };
    }
    Ok(InitSpec::Given(wxyz(&frame.to_enu(quaternion("init", obj)?))))
}

/// `[w, x, y, z]` of a unit quaternion.
#[inline(always)]
pub fn wxyz(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.w, q.i, q.j, q.k]
}

/// A new `(n, k)` float64 array filled by `fill` (given its row-major buffer) with the GIL
/// released.
pub fn fill_rows<'py, F>(py: Python<'py>, n: usize, k: usize, fill: F) -> Bound<'py, PyArray2<f64>>
where
    F: Send + FnOnce(&mut [f64]),
{
    let out = PyArray2::<f64>::zeros(py, [n, k], false);
    {
        let mut w = out.readwrite();
        let buf = w.as_slice_mut().expect("a new array is contiguous");
        py.detach(|| fill(buf));
    }
    out
}

/// The adaptive filter's clipping counters as the CLI's JSON has them (`clipping`):
/// gyro_samples, gyro_intervals, acc_samples, acc_intervals, bridge_switches; `None` for
/// the other filters (and without the saturation stage).
pub fn clipping<'py>(
    py: Python<'py>,
    d: &drift_core::advanced::PipelineDiagnostics<f64>,
) -> PyResult<Option<Bound<'py, pyo3::types::PyDict>>> {
    let Some(s) = d.saturation else { return Ok(None) };
    let c = pyo3::types::PyDict::new(py);
    c.set_item("gyro_samples", s.gyro.samples)?;
    c.set_item("gyro_intervals", s.gyro.intervals)?;
    c.set_item("acc_samples", s.acc.samples)?;
    c.set_item("acc_intervals", s.acc.intervals)?;
    c.set_item("bridge_switches", d.bridge_switches)?;
    Ok(Some(c))
}
