//! The one run-a-take: a whole recorded take through a [`PipelineConfig`], online or (the
//! adaptive filter) offline. The CLI (`drift-eval`) and the Python wheel both call [`run`];
//! neither runs a filter over a take itself (their std edge is `imu_io::run::run_take`).

use super::rows;
use super::survey::{first_pass, Survey};
use super::{FilterKind, FilterParams, Pipeline, PipelineConfig, PipelineDiagnostics};
use crate::compensation::CompensationMode;
use crate::filters::adaptive::{estimate_offline, OfflineScratch};
use crate::motion::Category;
use crate::sample::Sample;
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// The time steps of a take, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dt<'a, T: Real> {
    /// Every step is this long (1 / sample rate).
    Fixed(T),
    /// `dt[i]` is the time from sample i−1 to sample i (give the nominal step for i = 0).
    PerSample(&'a [T]),
}

impl<T: Real> Dt<'_, T> {
    /// The step before sample `i` (`i` below [`Self::limit`]).
    #[inline(always)]
    pub(crate) fn at(&self, i: usize) -> T {
        match self {
            Dt::Fixed(d) => *d,
            Dt::PerSample(d) => d[i],
        }
    }

    /// How many of `n` samples have a step.
    pub(crate) fn limit(&self, n: usize) -> usize {
        match self {
            Dt::Fixed(_) => n,
            Dt::PerSample(d) => n.min(d.len()),
        }
    }
}

/// What [`run`] did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunReport<T: Real> {
    /// Samples processed (the shortest of samples, a per-sample `dt` and `out`).
    pub n: usize,
    /// The first row whose orientation the filter had computed (its FQA start, or the first
    /// sample with a usable `dt` for a given start); rows before it hold a placeholder, not
    /// an estimate (write them as missing). `None` when the filter never started.
    pub start: Option<usize>,
    /// The first pass, when the mode needed one (`auto`, `rest`).
    pub survey: Option<Survey<T>>,
    /// The pipeline's diagnostics after the last sample (category applied, rest flag,
    /// offset, filter counters). Offline: the filter counters of the forward pass that found
    /// the rest phases, and the number of rest phases.
    pub diagnostics: PipelineDiagnostics<T>,
}

impl<T: Real> RunReport<T> {
    /// The category the run compensated with at the end (from the first pass for `auto`).
    pub fn category(&self) -> Option<Category> {
        self.diagnostics.category
    }

    /// A rest phase was found (in the first pass, or during the run).
    pub fn rest_found(&self) -> bool {
        self.survey.is_some_and(|s| s.rest_phases > 0) || self.diagnostics.rest_phases > 0
    }
}

/// Why [`run`] could not run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RunError {
    /// Only the adaptive filter has an offline entry point.
    OfflineUnsupported(FilterKind),
    /// The offline adaptive filter estimates the gyro offset itself (from every rest phase
    /// of the take): it runs with compensation `none` only.
    OfflineWithCompensation,
    /// An offline scratch slice holds fewer elements than the take has samples.
    ScratchTooShort {
        /// Samples in the run.
        needed: usize,
        /// Length of the shortest scratch slice.
        got: usize,
    },
}

impl core::fmt::Display for RunError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RunError::OfflineUnsupported(k) => {
                write!(f, "filter `{k}` has no offline entry point (only `adaptive` has)")
            }
            RunError::OfflineWithCompensation => f.write_str(
                "the offline adaptive filter has its own gyro-offset estimation: use it with compensation none",
            ),
            RunError::ScratchTooShort { needed, got } => {
                write!(f, "offline scratch holds {got} samples, the take has {needed}")
            }
        }
    }
}

impl core::error::Error for RunError {}

/// Runs `cfg` over a whole take, writing the orientation after each sample into `out`
/// (sensor → ENU). Stops at the shortest of `samples`, a per-sample `dt` and `out`.
///
/// Online (`offline` is `None`): `auto` and `rest` first survey the whole take (its
/// category and first rest phase, [`crate::advanced::survey`]) and run from that prior;
/// the other modes run exactly as a streaming [`Pipeline`] would.
///
/// Offline (`offline` holds the scratch memory, at least one element per sample): the
/// adaptive filter's whole-take estimate ([`crate::advanced::estimate_offline`]: offsets
/// from every rest phase, forward and backward passes blended). Other filters, or a
/// compensation mode other than `none`, are a [`RunError`]; nothing is written then.
///
/// ```
/// use drift_core::nalgebra::UnitQuaternion;
/// use drift_core::{run, CompensationMode, Dt, FilterKind, PipelineConfig, Sample};
/// let take = vec![Sample::<f64>::imu([0.0, 0.0, 0.1], [0.0, 0.0, 9.81]); 500];
/// let cfg = PipelineConfig::new(FilterKind::Mahony, CompensationMode::Auto);
/// let mut q = vec![UnitQuaternion::identity(); take.len()];
/// let report = run(&cfg, &take, Dt::Fixed(0.01), None, &mut q)?;
/// assert_eq!((report.n, report.start), (500, Some(0)));
/// # Ok::<(), drift_core::RunError>(())
/// ```
pub fn run<T: Real>(
    cfg: &PipelineConfig<T>,
    samples: &[Sample<T>],
    dt: Dt<'_, T>,
    offline: Option<&mut OfflineScratch<'_, T>>,
    out: &mut [UnitQuaternion<T>],
) -> Result<RunReport<T>, RunError> {
    run_each(cfg, samples, dt, offline, out, None::<fn(usize, &Pipeline<T>)>)
}

/// [`run`], also writing the filter's own gyro-offset estimate into `bias` (rad/s, sensor
/// frame, `bias[i]` after sample `i`; rows past `bias.len()` are not written). Online it is
/// the adaptive filter's estimate after each sample; offline, the offset each sample was
/// corrected with (the scratch's). The other filters estimate no offset of their own and
/// leave `bias` untouched (a compensation stage's rest offset is in
/// [`RunReport::diagnostics`]).
///
/// ```
/// use drift_core::advanced::run_with_bias;
/// use drift_core::nalgebra::{UnitQuaternion, Vector3};
/// use drift_core::{CompensationMode, Dt, FilterKind, PipelineConfig, Sample};
/// // At rest with a constant gyro offset of 0.01 rad/s about z.
/// let take = vec![Sample::<f64>::imu([0.0, 0.0, 0.01], [0.0, 0.0, 9.81]); 3000];
/// let cfg = PipelineConfig::new(FilterKind::Adaptive, CompensationMode::None);
/// let (mut q, mut b) = (vec![UnitQuaternion::identity(); 3000], vec![Vector3::zeros(); 3000]);
/// run_with_bias(&cfg, &take, Dt::Fixed(0.01), None, &mut q, &mut b)?;
/// assert!((b[2999].z - 0.01).abs() < 1e-3);
/// # Ok::<(), drift_core::RunError>(())
/// ```
pub fn run_with_bias<T: Real>(
    cfg: &PipelineConfig<T>,
    samples: &[Sample<T>],
    dt: Dt<'_, T>,
    offline: Option<&mut OfflineScratch<'_, T>>,
    out: &mut [UnitQuaternion<T>],
    bias: &mut [Vector3<T>],
) -> Result<RunReport<T>, RunError> {
    match offline {
        Some(scratch) => {
            let r = run_each(cfg, samples, dt, Some(&mut *scratch), out, None::<fn(usize, &Pipeline<T>)>)?;
            for (slot, b) in bias.iter_mut().zip(&scratch.bias[..r.n]) {
                *slot = *b;
            }
            Ok(r)
        }
        None => run_each(
            cfg,
            samples,
            dt,
            None,
            out,
            Some(|i: usize, p: &Pipeline<T>| {
                if let (Some(slot), Some(b)) = (bias.get_mut(i), p.filter_bias()) {
                    *slot = b;
                }
            }),
        ),
    }
}

/// The one loop behind [`run`] and [`run_with_bias`]: `each(i, pipeline)` after sample `i`
/// (online runs only). Without compensation and without `each` (`None`, from [`run`]) the
/// filter runs alone in [`rows::plain`] (the same orientations to the bit, tested).
fn run_each<T: Real, F: FnMut(usize, &Pipeline<T>)>(
    cfg: &PipelineConfig<T>,
    samples: &[Sample<T>],
    dt: Dt<'_, T>,
    offline: Option<&mut OfflineScratch<'_, T>>,
    out: &mut [UnitQuaternion<T>],
    mut each: Option<F>,
) -> Result<RunReport<T>, RunError> {
    let n = dt.limit(samples.len()).min(out.len());
    let (samples, out) = (&samples[..n], &mut out[..n]);
    if let Some(scratch) = offline {
        return run_offline(cfg, samples, dt, scratch, out);
    }
    if let (CompensationMode::None, None) = (cfg.mode, &each) {
        // No compensation: the filter alone, in the loop `advanced::run_rows` runs too.
        let ran = rows::plain(&cfg.filter, cfg.init, samples.iter().copied(), dt, out, |q| *q);
        return Ok(rows::report(cfg, n, ran));
    }
    let survey = first_pass(cfg, samples, dt);
    let mut p = Pipeline::with_prior(*cfg, survey.map(|s| s.prior()).unwrap_or_default());
    let mut start = None;
    for (i, (s, o)) in samples.iter().zip(out.iter_mut()).enumerate() {
        let step = p.update(s, dt.at(i));
        if start.is_none() && step.starts() {
            start = Some(i);
        }
        *o = p.quaternion();
        if let Some(f) = each.as_mut() {
            f(i, &p);
        }
    }
    Ok(RunReport { n, start, survey, diagnostics: p.diagnostics() })
}

fn run_offline<T: Real>(
    cfg: &PipelineConfig<T>,
    samples: &[Sample<T>],
    dt: Dt<'_, T>,
    scratch: &mut OfflineScratch<'_, T>,
    out: &mut [UnitQuaternion<T>],
) -> Result<RunReport<T>, RunError> {
    let FilterParams::Adaptive(params) = cfg.filter else {
        return Err(RunError::OfflineUnsupported(cfg.filter.kind()));
    };
    if cfg.mode != CompensationMode::None {
        return Err(RunError::OfflineWithCompensation);
    }
    let n = samples.len();
    let got = scratch.len();
    if got < n {
        return Err(RunError::ScratchTooShort { needed: n, got });
    }
    let r = estimate_offline(&params, cfg.init, samples, dt, scratch, out);
    let diagnostics = PipelineDiagnostics {
        filter: r.diagnostics,
        at_rest: false,
        category: None,
        b: Vector3::zeros(),
        bias: None,
        correction: Vector3::zeros(),
        leak_axes: [false; 3],
        rest_phases: u32::try_from(r.rest_phases).unwrap_or(u32::MAX),
        switches: 0,
        saturation: params.saturation_stage.then_some(r.saturation),
        bridge_switches: r.bridge_switches,
    };
    Ok(RunReport { n, start: r.start, survey: None, diagnostics })
}
