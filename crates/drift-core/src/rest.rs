//! Rest detection and the gyroscope offset at rest: the paper's static calibration (Brock &
//! Ohgi 2016 §3) done online at every rest phase. One detector, used by the compensation
//! stage (`rest`, `auto`, `online`), the first pass over a take, and the adaptive filter.
//!
//! A candidate *run* is a stretch of samples each within `th_gyr` of the run's mean gyro
//! and (when the accelerometer is usable) within `th_acc` of its mean specific force, with
//! a mean gyro of at most `max_offset` on every axis (a slow turn is not an offset); a
//! sample that fails starts a new run. A run that has lasted `min_duration` is a rest phase.
//! The tests compare against the mean without dividing: |n·x − Σx| ≤ n·th.
//!
//! Two offset estimates come out:
//! - the mean raw angular rate over the whole run, its first `min_duration` included
//!   ([`RestDetector::bias`]): refreshed every [`BIAS_REFRESH`] samples while the phase
//!   lasts and exactly when it ends, kept until a later phase replaces it (offsets drift
//!   with temperature: the latest is the best guess), never a mean above `max_offset`. The
//!   compensation stage subtracts it; the adaptive filter's offline passes use each phase's
//!   mean the same way;
//! - the low-pass angular rate ([`RestDetector::lowpass_gyr`], second order, Butterworth,
//!   time constant `tau`), one measurement per sample, which the adaptive filter's Kalman
//!   update takes while at rest, as VQF does (Laidig & Seel, "VQF: Highly accurate IMU
//!   orientation estimation with bias estimation and magnetic disturbance rejection",
//!   Information Fusion 91, 2023, doi:10.1016/j.inffus.2022.10.014, §3.3).
//!
//! Why the run-mean test and not VQF's low-pass deviations: both were measured as the one
//! detector of the compensation stage and of the adaptive filter on the twelve BROAD trials
//! (adaptive online/offline total 1.6938/1.3701 vs 1.6937/1.3697; compensation rest/auto
//! 4.111/32.62 vs 4.111/32.59, all within 0.3 %), but the low-pass test flags rest only once
//! its filters have settled after the motion (3.7 s after a 2 rad/s motion stops, against
//! 1.5 s here: test `rest_detector_finds_rest_and_offset`), so it misses short breaks
//! entirely; the low-pass rate as the adaptive filter's measurement is 0.3 % better online
//! than the run's mean (1.6938 vs 1.6983), so both are kept.

use crate::filter::{check, StateError};
use crate::lowpass::{same_dt, Lowpass3, LpCoef};
use crate::motion::classifier::MAX_RATE;
use crate::sample::{dt_ok, finite3, usable3, Sample};
use crate::Real;
use nalgebra::Vector3;

const DEG: f64 = core::f64::consts::PI / 180.0;

/// Parameters of the rest detector; SI units, independent of the sample rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RestParams<T: Real> {
    /// Gyroscope deviation threshold, rad/s: every sample of a rest phase lies within this
    /// distance of the phase's mean gyro. Default 2 °/s (0.0349 rad/s). 0 never detects
    /// rest.
    pub th_gyr: T,
    /// Accelerometer deviation threshold, m/s², the same test on the specific force (when
    /// usable). Default 0.5. 0 never detects rest.
    pub th_acc: T,
    /// Largest plausible gyroscope offset, rad/s per axis: a still stretch whose mean gyro
    /// is larger is a slow turn, not an offset. Default 2 °/s (0.0349 rad/s; MEMS offsets
    /// are typically below 1 °/s; the adaptive filter's `bias_clip`). 0 detects rest only
    /// with an exactly zero mean.
    pub max_offset: T,
    /// Time the tests must hold before rest is flagged, s. Default 1.5. 0 flags rest from
    /// the first still sample.
    pub min_duration: T,
    /// Time constant of the low-pass angular rate ([`RestDetector::lowpass_gyr`], the
    /// adaptive filter's measurement at rest), s. Default 0.5 (VQF's value). 0 or less: no
    /// filtering. Does not change what is detected.
    pub tau: T,
}

impl<T: Real> Default for RestParams<T> {
    fn default() -> Self {
        Self {
            th_gyr: T::lit(2.0 * DEG),
            th_acc: T::lit(0.5),
            max_offset: T::lit(2.0 * DEG),
            min_duration: T::lit(1.5),
            tau: T::lit(0.5),
        }
    }
}

/// The detector's coefficients for one `dt` (derived once per change of `dt`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RestCoeffs<T: Real> {
    /// Low-pass coefficients.
    pub k: LpCoef<T>,
    /// `th_gyr²`, (rad/s)².
    pub gyr2: T,
    /// `th_acc²`, (m/s²)².
    pub acc2: T,
}

impl<T: Real> RestCoeffs<T> {
    /// Coefficients of `p` for step `dt`.
    pub(crate) fn new(p: &RestParams<T>, dt: T) -> Self {
        Self {
            k: LpCoef::new(p.tau, T::lit(core::f64::consts::FRAC_1_SQRT_2), dt),
            gyr2: p.th_gyr * p.th_gyr,
            acc2: p.th_acc * p.th_acc,
        }
    }
}

/// While at rest, the published offset is refreshed every this many samples (a division
/// per refresh instead of per sample).
pub(crate) const BIAS_REFRESH: u32 = 16;

/// A usable `dt` and a gyro sample within [`MAX_RATE`] on every axis (NaN compares false
/// and ±inf exceeds the cap: one test refuses all three).
#[inline(always)]
fn accepted<T: Real>(s: &Sample<T>, dt: T) -> bool {
    let cap = T::lit(MAX_RATE);
    dt_ok(dt) && s.gyr.x.abs() <= cap && s.gyr.y.abs() <= cap && s.gyr.z.abs() <= cap
}

/// State of the rest detector (`Copy`; save it with `state`, resume with `set_state`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RestState<T: Real> {
    /// Low-pass angular rate, rad/s (includes the gyroscope offset).
    pub(crate) gyr_lp: Lowpass3<T>,
    /// Sum of the raw gyro over the current candidate run, rad/s.
    pub(crate) run_gyr: Vector3<T>,
    /// Sum of the usable accelerometer samples of the run, m/s².
    pub(crate) run_acc: Vector3<T>,
    /// Samples in the run (0: no run).
    pub(crate) run_n: u32,
    /// Samples of the run with a usable accelerometer.
    pub(crate) run_acc_n: u32,
    /// Duration of the run, s.
    pub(crate) run_s: T,
    /// `true` while at rest (the run has lasted `min_duration`).
    pub(crate) at_rest: bool,
    /// Mean raw gyro over the most recent rest phase, rad/s; `None` before the first.
    pub(crate) bias: Option<Vector3<T>>,
    /// Rest phases seen.
    pub(crate) phases: u32,
    /// Samples flagged at rest.
    pub(crate) rest_samples: u32,
    /// Samples ignored (non-finite or implausible gyro, bad dt).
    pub(crate) skipped: u32,
    /// The step the low-pass coefficients were derived for, s (0: not yet); part of the
    /// state so that a resumed run derives the same coefficients.
    pub(crate) lp_dt: T,
}

impl<T: Real> RestState<T> {
    /// Every value finite.
    pub(crate) fn is_valid(&self) -> bool {
        self.gyr_lp.is_finite()
            && finite3(&self.run_gyr)
            && finite3(&self.run_acc)
            && self.run_s.finite()
            && self.bias.is_none_or(|b| finite3(&b))
            && self.lp_dt.finite()
            && self.lp_dt >= T::zero()
    }

    /// One sample (the accelerometer is tested when usable); returns whether the sensor is
    /// at rest after it. A non-finite or implausible gyro (above [`MAX_RATE`] on an axis) or
    /// a bad `dt` is counted and changes nothing else.
    /// The low-pass angular rate ([`RestDetector::lowpass_gyr`]) is not stepped here: the
    /// filters that embed the state do not read it.
    #[inline(always)]
    pub(crate) fn update(&mut self, p: &RestParams<T>, c: &RestCoeffs<T>, s: &Sample<T>, dt: T) -> bool {
        if !accepted(s, dt) {
            self.skipped = self.skipped.saturating_add(1);
            return self.at_rest;
        }
        let acc = usable3(&s.acc).then_some(&s.acc);
        // The sample against the run's mean m = S/n, without dividing: |n x − S| ≤ n·th.
        let n = T::lit(self.run_n as f64);
        let na = T::lit(self.run_acc_n as f64);
        let fits = self.run_n > 0
            && (s.gyr * n - self.run_gyr).norm_squared() <= c.gyr2 * n * n
            && acc.is_none_or(|a| self.run_acc_n == 0 || (a * na - self.run_acc).norm_squared() <= c.acc2 * na * na);
        if !fits {
            if self.at_rest {
                // The phase ends: its full mean, this sample excluded.
                self.publish(p, self.run_gyr, self.run_n);
            }
            self.at_rest = false;
            self.run_gyr = Vector3::zeros();
            self.run_acc = Vector3::zeros();
            self.run_n = 0;
            self.run_acc_n = 0;
            self.run_s = T::zero();
        }
        // This sample joins the run (or starts a new one).
        let (prev_gyr, prev_n) = (self.run_gyr, self.run_n);
        self.run_gyr += s.gyr;
        self.run_n = self.run_n.saturating_add(1);
        if let Some(a) = acc {
            self.run_acc += a;
            self.run_acc_n = self.run_acc_n.saturating_add(1);
        }
        self.run_s = (self.run_s + dt).min(T::lit(1e6));
        // A mean above `max_offset` is a slow turn, not an offset (|S|∞ ≤ n·max_offset,
        // without dividing; n ≥ 1 here).
        let n = T::lit(self.run_n as f64);
        let plausible = self.run_gyr.amax() <= p.max_offset * n && p.th_gyr > T::zero() && p.th_acc > T::zero();
        let was = self.at_rest;
        self.at_rest = plausible && self.run_s >= p.min_duration;
        if self.at_rest {
            if !was {
                self.phases = self.phases.saturating_add(1);
            }
            self.rest_samples = self.rest_samples.saturating_add(1);
            // `%` rather than `is_multiple_of` (Rust 1.87) for the 1.85 MSRV.
            #[allow(clippy::manual_is_multiple_of)]
            if !was || self.rest_samples % BIAS_REFRESH == 0 {
                self.publish(p, self.run_gyr, self.run_n);
            }
        } else if was {
            // The phase ends because this sample made the mean implausible: the mean
            // without it (plausible, it was at rest a sample ago).
            self.publish(p, prev_gyr, prev_n);
        }
        self.at_rest
    }

    /// The mean raw gyro of the current candidate run, rad/s (`None` without a run): while
    /// at rest, the phase's offset so far, free of the motion before it (a low-pass rate
    /// still carries the tail of that motion when rest is first flagged).
    #[inline(always)]
    pub(crate) fn run_mean(&self) -> Option<(Vector3<T>, u32)> {
        (self.run_n > 0).then(|| (self.run_gyr / T::lit(self.run_n as f64), self.run_n))
    }

    /// Publishes the mean `sum / n` as the offset, unless it is not a plausible offset
    /// (above `max_offset` on an axis, or non-finite).
    #[inline(never)]
    fn publish(&mut self, p: &RestParams<T>, sum: Vector3<T>, n: u32) {
        if n == 0 {
            return;
        }
        let m = sum / T::lit(n as f64);
        if finite3(&m) && m.amax() <= p.max_offset {
            self.bias = Some(m);
        }
    }
}

/// Flags rest from gyroscope and accelerometer deviations held over a minimum duration and
/// estimates the gyroscope offset there (see the module docs: the paper's §3 calibration at
/// every rest phase). Fixed-size state, no allocation.
#[derive(Clone, Copy, Debug)]
pub struct RestDetector<T: Real> {
    params: RestParams<T>,
    coeffs: RestCoeffs<T>,
    state: RestState<T>,
}

impl<T: Real> Default for RestDetector<T> {
    fn default() -> Self {
        Self::new(RestParams::default())
    }
}

impl<T: Real> RestDetector<T> {
    /// A detector with `params`.
    pub fn new(params: RestParams<T>) -> Self {
        Self { params, coeffs: RestCoeffs::new(&params, T::lit(0.01)), state: RestState::default() }
    }

    /// The parameters in use.
    pub fn params(&self) -> RestParams<T> {
        self.params
    }

    /// Feeds one sample (gyro rad/s, accelerometer m/s² when usable) taken `dt` s after the
    /// previous one; returns whether the sensor is at rest after it.
    #[inline]
    pub fn update(&mut self, s: &Sample<T>, dt: T) -> bool {
        if dt_ok(dt) && !same_dt(self.state.lp_dt, dt) {
            self.coeffs = RestCoeffs::new(&self.params, dt);
            self.state.lp_dt = dt;
        }
        if accepted(s, dt) {
            self.state.gyr_lp.step(&s.gyr, &self.coeffs.k);
        }
        self.state.update(&self.params, &self.coeffs, s, dt)
    }

    /// `true` while at rest.
    pub fn at_rest(&self) -> bool {
        self.state.at_rest
    }

    /// The gyro offset (rad/s): the mean raw rate of the most recent rest phase (of the
    /// current one while it lasts), if any was seen.
    pub fn bias(&self) -> Option<Vector3<T>> {
        self.state.bias
    }

    /// The low-pass angular rate, rad/s: while at rest, a measurement of the offset.
    pub fn lowpass_gyr(&self) -> Vector3<T> {
        self.state.gyr_lp.y
    }

    /// How long the current candidate run has lasted, s (the rest phase so far, while at
    /// rest).
    pub(crate) fn run_duration(&self) -> T {
        self.state.run_s
    }

    /// Rest phases seen.
    pub fn phases(&self) -> u32 {
        self.state.phases
    }

    /// Samples flagged at rest.
    pub fn rest_samples(&self) -> u32 {
        self.state.rest_samples
    }

    /// Samples ignored (non-finite or implausible gyro, bad dt).
    pub fn skipped(&self) -> u32 {
        self.state.skipped
    }

    /// A copy of the state.
    pub fn state(&self) -> RestState<T> {
        self.state
    }

    /// Replaces the state (resume a run); refuses non-finite values.
    pub fn set_state(&mut self, s: RestState<T>) -> Result<(), StateError> {
        check(s.is_valid())?;
        self.state = s;
        if s.lp_dt > T::zero() {
            self.coeffs = RestCoeffs::new(&self.params, s.lp_dt);
        }
        Ok(())
    }

    /// Forgets everything (runs, phases, offset).
    pub fn reset(&mut self) {
        self.state = RestState::default();
    }
}
