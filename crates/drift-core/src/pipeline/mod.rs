//! The whole chain for one sensor: compensation stage → fusion filter → orientation
//! (Brock & Ohgi 2016 §6.2, the "adaptive two-step filter"), chosen at run time.
//!
//! - `config`: [`PipelineConfig`], filter ([`FilterParams`]) + compensation mode and
//!   parameters + start.
//! - [`Pipeline`]: streaming, one [`Pipeline::update`] per sample.
//! - `run_take`: [`run`] over a whole take (fixed or per-sample `dt`), with the first pass
//!   `auto` and `rest` need, the adaptive filter's offline passes, and the first row with
//!   an orientation; the one run-a-take the CLI and the wheel call.
//! - `rows`: one filter without compensation over a take given as row slices
//!   ([`run_rows`], the array callers' batch entry point), the loop [`run`] runs too when
//!   there is no compensation.
//! - `survey`: that first pass alone (category, Table 2 statistics, rest phases), and the
//!   compensation stage alone over a take (corrected gyro out).
//! - `any`: the run-time filter choice behind the one [`OrientationFilter`] trait.
//!
//! The CLI and the Python wheel parse their names with [`FilterKind::parse`] and
//! [`CompensationMode::parse`], so both accept exactly the same words.

mod any;
mod config;
mod rows;
mod run_take;
mod survey;

pub use any::{AnyFilter, AnyState};
pub use config::{FilterKind, FilterParams, PipelineConfig};
pub use rows::{run_rows, Rows};
pub use run_take::{run, run_with_bias, Dt, RunError, RunReport};
pub use survey::{compensate, survey, CompensateReport, Survey};

use crate::compensation::{CompensationMode, CompensationStage, Prior, StageState};
use crate::diagnostics::{Diagnostics, Step};
use crate::filter::{OrientationFilter, StateError};
use crate::motion::Category;
use crate::sample::Sample;
use crate::saturation::SaturationDiagnostics;
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Counters and flags of a pipeline; `Copy`, cheap to read every sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineDiagnostics<T: Real> {
    /// The filter's counters (updates, skipped, gyro-only, magnetometer degraded).
    pub filter: Diagnostics,
    /// The rest detector flags rest now (only in modes that run it: rest, auto, online).
    pub at_rest: bool,
    /// Category applied (`category`) or found (`auto`, `online`).
    pub category: Option<Category>,
    /// Bias rate applied now, 1/s per axis (the paper's b, or the leak rate on the axes
    /// the leak pulls now).
    pub b: Vector3<T>,
    /// Gyro offset subtracted now, rad/s.
    pub bias: Option<Vector3<T>>,
    /// The correction subtracted after the offset, rad/s: the paper's accumulated D
    /// (`fixed`, `category`) or the leak's (`auto`, `online`).
    pub correction: Vector3<T>,
    /// The axes the leak pulls toward the start attitude now (`auto`, `online`).
    pub leak_axes: [bool; 3],
    /// Rest phases found so far.
    pub rest_phases: u32,
    /// Category changes so far.
    pub switches: u32,
    /// The adaptive filter's saturation stage (issue 11, docs/sport.md): clipped
    /// gyroscope and accelerometer samples and intervals, bridged samples, impacts; `None`
    /// for the other filters and without the stage.
    pub saturation: Option<SaturationDiagnostics>,
    /// Times the adaptive filter's bridge check switched to the other rate (bridged or
    /// measured) after a clipped stretch.
    pub bridge_switches: u32,
}

/// A saved pipeline run (resume with [`Pipeline::set_state`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipelineState<T: Real> {
    /// Compensation stage.
    pub(crate) stage: StageState<T>,
    /// Filter.
    pub(crate) filter: AnyState<T>,
}

/// Compensation stage + fusion filter, one update per sample. No allocation, no boxes.
///
/// ```
/// use drift_core::{CompensationMode, FilterKind, Pipeline, PipelineConfig, Sample};
/// # let (g, a) = ([0.01f32, 0.0, 0.0], [0.0, 0.0, 9.81]);
/// // Madgwick (weak preset) behind the rest-offset compensation, FQA start.
/// let mut p = Pipeline::<f32>::new(PipelineConfig::new(FilterKind::Madgwick, CompensationMode::Rest));
/// p.update(&Sample::imu(g, a), 0.01);
/// let [w, x, y, z] = p.wxyz();
/// # assert!((w * w + x * x + y * y + z * z - 1.0).abs() < 1e-5);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Pipeline<T: Real> {
    cfg: PipelineConfig<T>,
    stage: CompensationStage<T>,
    filter: AnyFilter<T>,
}

impl<T: Real> Pipeline<T> {
    /// A pipeline for `cfg`. A streaming `auto` classifies the take so far; use
    /// [`Pipeline::with_prior`] (or [`run`]) to classify the whole take first.
    pub fn new(cfg: PipelineConfig<T>) -> Self {
        Self::with_prior(cfg, Prior::default())
    }

    /// A pipeline that starts from what a first pass found ([`survey`]).
    pub fn with_prior(cfg: PipelineConfig<T>, prior: Prior<T>) -> Self {
        Self {
            cfg,
            stage: CompensationStage::with_prior(cfg.mode, cfg.compensation, cfg.rest, cfg.classifier, prior),
            filter: AnyFilter::new(cfg.filter, cfg.init),
        }
    }

    /// One sample taken `dt` seconds after the previous one: compensate the gyro, then
    /// run the filter on the corrected sample.
    #[inline]
    pub fn update(&mut self, s: &Sample<T>, dt: T) -> Step {
        if let CompensationMode::None = self.cfg.mode {
            // Nothing to correct: hand the caller's sample straight to the filter.
            return self.filter.update(s, dt);
        }
        let gyr = self.stage.process(s, dt);
        let c = Sample { gyr, acc: s.acc, mag: s.mag };
        self.filter.update(&c, dt)
    }

    /// Current orientation, sensor → ENU.
    #[inline]
    pub fn quaternion(&self) -> UnitQuaternion<T> {
        self.filter.quaternion()
    }

    /// The orientation as plain numbers `[w, x, y, z]` (sensor → ENU).
    #[inline]
    pub fn wxyz(&self) -> [T; 4] {
        let q = self.quaternion();
        [q.w, q.i, q.j, q.k]
    }

    /// The fusion filter's own gyro-offset estimate, rad/s (the adaptive filter's).
    #[inline]
    pub(crate) fn filter_bias(&self) -> Option<Vector3<T>> {
        self.filter.gyro_bias()
    }

    /// Filter counters and stage flags.
    pub fn diagnostics(&self) -> PipelineDiagnostics<T> {
        let d = self.stage.diagnostics();
        PipelineDiagnostics {
            filter: self.filter.diagnostics(),
            at_rest: d.at_rest,
            category: d.category,
            b: d.b,
            bias: d.bias,
            correction: d.correction,
            leak_axes: d.leak_axes,
            rest_phases: d.rest_phases,
            switches: d.switches,
            saturation: self.filter.saturation().map(|s| s.0),
            bridge_switches: self.filter.saturation().map_or(0, |s| s.1),
        }
    }

    /// A copy of the state.
    pub fn state(&self) -> PipelineState<T> {
        PipelineState { stage: self.stage.state(), filter: self.filter.state() }
    }

    /// Replaces the state (resume a saved run). A filter state of another kind
    /// ([`StateError::WrongKind`]) or a state with a non-finite or out-of-range value
    /// ([`StateError::Invalid`]) is refused, and the pipeline left unchanged.
    pub fn set_state(&mut self, s: PipelineState<T>) -> Result<(), StateError> {
        let saved = *self;
        let r = self.filter.set_state(s.filter).and_then(|()| self.stage.set_state(s.stage));
        if r.is_err() {
            *self = saved;
        }
        r
    }

    /// Back to the start (a prior given to [`Pipeline::with_prior`] is kept).
    pub fn reset(&mut self) {
        self.stage.reset();
        self.filter.reset();
    }

    /// The configuration.
    pub fn config(&self) -> &PipelineConfig<T> {
        &self.cfg
    }
}
