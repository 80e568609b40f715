//! One filter, no compensation, over a whole take: the loop both batch entry points share.
//!
//! [`run_rows`] takes the take as row slices (`[T; 3]` per sample, what array callers such
//! as the Python wheel hold) and writes `[w, x, y, z]` rows; [`run`](super::run) takes it as
//! [`Sample`]s and calls the same loop when the configuration has no compensation. The loop
//! is monomorphic in the filter (one `match` on the kind before it, not one per sample), so
//! the step is inlined and the filter's state stays in registers from one sample to the
//! next; the time step's kind is also decided before the loop.

use super::config::FilterParams;
use super::run_take::{Dt, RunReport};
use super::{Pipeline, PipelineConfig};
use crate::diagnostics::Diagnostics;
use crate::filter::{Init, OrientationFilter};
use crate::filters::{Adaptive, GyroIntegration, Kalman, Madgwick, Mahony};
use crate::sample::Sample;
use crate::saturation::SaturationDiagnostics;
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// A take as row slices: sample i is `gyr[i]` (rad/s), `acc[i]` (m/s²) and `mag[i]` (µT),
/// sensor frame. The slices may differ in length; a run stops at the shortest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rows<'a, T: Real> {
    /// Angular velocities, rad/s.
    pub gyr: &'a [[T; 3]],
    /// Specific forces, m/s²; `None`: no accelerometer (the filters run gyro-only, and an
    /// FQA start never comes).
    pub acc: Option<&'a [[T; 3]]>,
    /// Magnetic fields, µT; `None`: 6-axis samples.
    pub mag: Option<&'a [[T; 3]]>,
}

impl<T: Real> Rows<'_, T> {
    /// Samples in the take (the shortest given slice).
    pub fn len(&self) -> usize {
        let n = self.gyr.len();
        let n = self.acc.map_or(n, |a| n.min(a.len()));
        self.mag.map_or(n, |m| n.min(m.len()))
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Runs one filter (`filter`, starting as `init` says), without compensation, over a take
/// given as row slices, writing the orientation after each sample into `out` as
/// `[w, x, y, z]` (sensor → ENU). Stops at the shortest of the rows, a per-sample `dt` and
/// `out`.
///
/// The same loop as [`run`](crate::run) with [`crate::CompensationMode::None`] (it is that
/// run, on rows): the same orientations to the bit and the same report (`start`: the first
/// row with an orientation; rows before it hold the identity placeholder, not an estimate;
/// `survey`: `None`).
///
/// ```
/// use drift_core::advanced::{run_rows, Rows};
/// use drift_core::{Dt, FilterKind, FilterParams, Init};
/// let (gyr, acc) = (vec![[0.0, 0.0, 0.1]; 500], vec![[0.0, 0.0, 9.81]; 500]);
/// let rows = Rows { gyr: &gyr, acc: Some(&acc), mag: None };
/// let mut q = vec![[0.0; 4]; 500];
/// let r = run_rows(&FilterParams::<f64>::new(FilterKind::Madgwick), Init::Fqa, rows, Dt::Fixed(0.01), &mut q);
/// assert_eq!((r.n, r.start), (500, Some(0)));
/// ```
pub fn run_rows<T: Real>(
    filter: &FilterParams<T>,
    init: Init<T>,
    rows: Rows<'_, T>,
    dt: Dt<'_, T>,
    out: &mut [[T; 4]],
) -> RunReport<T> {
    let n = dt.limit(rows.len()).min(out.len());
    let out = &mut out[..n];
    let v = |r: &[T; 3]| Vector3::new(r[0], r[1], r[2]);
    let g = rows.gyr.iter();
    let ran = match (rows.acc, rows.mag) {
        // Which measurements there are is decided once, outside the loop.
        (Some(acc), Some(mag)) => {
            let s = g.zip(acc).zip(mag).map(|((g, a), m)| Sample::marg(*g, *a, *m));
            plain(filter, init, s, dt, out, wxyz)
        }
        (Some(acc), None) => plain(filter, init, g.zip(acc).map(|(g, a)| Sample::imu(*g, *a)), dt, out, wxyz),
        (None, Some(mag)) => {
            let s = g.zip(mag).map(|(g, m)| Sample { gyr: v(g), acc: Vector3::zeros(), mag: Some(v(m)) });
            plain(filter, init, s, dt, out, wxyz)
        }
        (None, None) => {
            let s = g.map(|g| Sample { gyr: v(g), acc: Vector3::zeros(), mag: None });
            plain(filter, init, s, dt, out, wxyz)
        }
    };
    let cfg = PipelineConfig { filter: *filter, init, ..PipelineConfig::default() };
    report(&cfg, n, ran)
}

/// `[w, x, y, z]` of `q`.
#[inline(always)]
fn wxyz<T: Real>(q: &UnitQuaternion<T>) -> [T; 4] {
    [q.w, q.i, q.j, q.k]
}

/// What [`plain`] ran: the first sample with an orientation, the filter's counters and the
/// adaptive filter's saturation counters and bridge-check switches.
pub(crate) struct Ran {
    start: Option<usize>,
    diag: Diagnostics,
    saturation: Option<(SaturationDiagnostics, u32)>,
}

/// The report of a run without compensation: the stage's diagnostics are those of a stage
/// that never ran (as in a [`Pipeline`] with no compensation), the filter's are `ran`'s.
pub(crate) fn report<T: Real>(cfg: &PipelineConfig<T>, n: usize, ran: Ran) -> RunReport<T> {
    let mut diagnostics = Pipeline::new(*cfg).diagnostics();
    diagnostics.filter = ran.diag;
    diagnostics.saturation = ran.saturation.map(|s| s.0);
    diagnostics.bridge_switches = ran.saturation.map_or(0, |s| s.1);
    RunReport { n, start: ran.start, survey: None, diagnostics }
}

/// The shared loop: `filter` (starting as `init` says) over `samples` with steps `dt`,
/// `out[i] = put(q)` after sample i; stops at the shortest of the three.
#[inline]
pub(crate) fn plain<T: Real, O>(
    filter: &FilterParams<T>,
    init: Init<T>,
    samples: impl Iterator<Item = Sample<T>>,
    dt: Dt<'_, T>,
    out: &mut [O],
    put: impl Fn(&UnitQuaternion<T>) -> O,
) -> Ran {
    let ran = |(start, f): (Option<usize>, Diagnostics)| Ran { start, diag: f, saturation: None };
    match *filter {
        FilterParams::Gi(p) => ran(steps::<T, GyroIntegration<T>, O>(p, init, samples, dt, out, put).0),
        FilterParams::Madgwick(p) => ran(steps::<T, Madgwick<T>, O>(p, init, samples, dt, out, put).0),
        FilterParams::Mahony(p) => ran(steps::<T, Mahony<T>, O>(p, init, samples, dt, out, put).0),
        FilterParams::Kalman(p) => ran(steps::<T, Kalman<T>, O>(p, init, samples, dt, out, put).0),
        FilterParams::Adaptive(p) => {
            let (r, f) = steps::<T, Adaptive<T>, O>(p, init, samples, dt, out, put);
            Ran { saturation: f.clipping(), ..ran(r) }
        }
    }
}

/// [`plain`] for one filter type, with the kind of `dt` decided before the loop.
#[inline(always)]
fn steps<T: Real, F: OrientationFilter<T>, O>(
    params: F::Params,
    init: Init<T>,
    samples: impl Iterator<Item = Sample<T>>,
    dt: Dt<'_, T>,
    out: &mut [O],
    put: impl Fn(&UnitQuaternion<T>) -> O,
) -> ((Option<usize>, Diagnostics), F) {
    match dt {
        Dt::Fixed(d) => each::<T, F, O>(params, init, samples, core::iter::repeat(d), out, put),
        Dt::PerSample(d) => each::<T, F, O>(params, init, samples, d.iter().copied(), out, put),
    }
}

/// The loop itself, one function per filter type and kind of `dt`. Kept out of line so
/// that the filter's step is inlined into it (the inliner's budget is per function: inlined
/// into [`plain`], five filters' loops would share one), and the filter is made inside it,
/// so that its state is local and kept in registers.
#[inline(never)]
fn each<T: Real, F: OrientationFilter<T>, O>(
    params: F::Params,
    init: Init<T>,
    samples: impl Iterator<Item = Sample<T>>,
    dts: impl Iterator<Item = T>,
    out: &mut [O],
    put: impl Fn(&UnitQuaternion<T>) -> O,
) -> ((Option<usize>, Diagnostics), F) {
    let mut f = F::new(params, init);
    let mut start = None;
    for (i, ((s, dt), o)) in samples.zip(dts).zip(out.iter_mut()).enumerate() {
        let step = f.update(&s, dt);
        if start.is_none() && step.starts() {
            start = Some(i);
        }
        *o = put(&f.quaternion());
    }
    ((start, f.diagnostics()), f)
}
