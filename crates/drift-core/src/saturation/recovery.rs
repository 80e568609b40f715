//! The recovery signal: how uncertain the orientation is after clipping or an impact, and
//! which accelerometer samples must not correct it.
//!
//! - **Accelerometer untrusted** while any accelerometer axis is clipped or the
//!   accelerometer is unusable, and for `hold_t` after each such sample; with
//!   `impacts_untrusted` also while `|a| > impact_acc` (an impact: landing, kick, heel
//!   strike). Off by default: the linear acceleration of a motion that returns to rest
//!   integrates to zero, so holding out only its large samples biases the inclination
//!   (measured on BROAD, docs/sport.md), while a clipped sample has lost part of it.
//! - **Uncertainty** `σ` (rad): every bridged sample adds `rel_uncertainty · |excess| · dt`
//!   (the angle the bridge made up), every catch-up `rel_uncertainty · |catch-up|`, every
//!   impact onset `impact_uncertainty`. It decays as `σ ← σ · exp(−dt / τ)` with
//!   `τ = tau_quasi_static` in quasi-static samples (slow rotation, `|a| ≈ g`, accelerometer
//!   trusted: the filter re-levels there) and `τ = tau_motion` otherwise. `recovering` is
//!   `σ > threshold`.

use super::params::RecoveryParams;
use crate::Real;

/// State of the recovery signal.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RecoveryState<T: Real> {
    /// Orientation uncertainty, rad.
    pub sigma: T,
    /// Time the accelerometer stays untrusted, s.
    pub hold: T,
    /// The previous sample was an impact (for counting onsets).
    pub impact: bool,
}

/// Coefficients of the recovery signal for one `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecoveryCoef<T: Real> {
    /// Decay factor per quasi-static step.
    pub decay_qs: T,
    /// Decay factor per step in motion.
    pub decay_motion: T,
    /// Square of `qs_rate`, (rad/s)² (NaN when no rate qualifies).
    pub qs_rate2: T,
    /// `hold_t`, s (0 when negative or not finite).
    pub hold_t: T,
    /// `rel_uncertainty` (0 when negative or not finite).
    pub rel: T,
    /// `impact_uncertainty`, rad (0 when negative or not finite).
    pub impact_sigma: T,
}

fn decay<T: Real>(tau: T, dt: T, zero: T) -> T {
    if !(tau.finite() && tau > T::zero()) {
        return zero;
    }
    let k = (-dt / tau).exp();
    if k.finite() {
        k.max(T::zero()).min(T::one())
    } else {
        zero
    }
}

impl<T: Real> RecoveryCoef<T> {
    /// Coefficients for `dt` (s).
    pub fn new(p: &RecoveryParams<T>, dt: T) -> Self {
        Self {
            decay_qs: decay(p.tau_quasi_static, dt, T::zero()),
            decay_motion: decay(p.tau_motion, dt, T::one()),
            // `|ω| < qs_rate` as `|ω|² < qs_rate²` (no rate is below a negative or NaN bound).
            qs_rate2: if p.qs_rate > T::zero() { p.qs_rate * p.qs_rate } else { T::lit(f64::NAN) },
            hold_t: if p.hold_t.finite() { p.hold_t.max(T::zero()) } else { T::zero() },
            rel: if p.rel_uncertainty.finite() { p.rel_uncertainty.max(T::zero()) } else { T::zero() },
            impact_sigma: if p.impact_uncertainty.finite() { p.impact_uncertainty.max(T::zero()) } else { T::zero() },
        }
    }
}

/// What the recovery signal says about one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RecoveryOut<T: Real> {
    /// Do not correct the orientation with this accelerometer sample.
    pub acc_untrusted: bool,
    /// `|a| > impact_acc` or a clipped accelerometer.
    pub impact: bool,
    /// This sample started an impact.
    pub impact_onset: bool,
    /// The sample is quasi-static (and the accelerometer trusted).
    pub quasi_static: bool,
    /// Orientation uncertainty after this sample, rad.
    pub sigma: T,
    /// `sigma > threshold`.
    pub recovering: bool,
}

/// Inputs of one recovery step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RecoveryIn<T: Real> {
    /// `|a|`, m/s^2 (`None` = unusable accelerometer).
    pub acc_norm: Option<T>,
    /// Any accelerometer axis clipped.
    pub acc_clipped: bool,
    /// `|ω|²` of the corrected rate, (rad/s)² (compared with the square of the quasi-static
    /// rate: no square root per sample).
    pub rate2: T,
    /// Angle the bridge made up in this sample (excess and catch-up), rad, ≥ 0.
    pub bridged: T,
    /// A gyroscope axis is clipped.
    pub gyro_clipped: bool,
}

/// The motion part of the quasi-static test: `|ω|² < qs_rate²` and `| |a| − g | < qs_acc`
/// (the accelerometer trusted and the gyroscope unclipped are the caller's part).
#[inline(always)]
pub(crate) fn slow_and_level<T: Real>(p: &RecoveryParams<T>, c: &RecoveryCoef<T>, rate2: T, acc_norm: T) -> bool {
    rate2 < c.qs_rate2 && (acc_norm - p.gravity).abs() < p.qs_acc
}

impl<T: Real> RecoveryState<T> {
    /// One step of `dt` seconds.
    #[inline(always)]
    pub fn step(&mut self, p: &RecoveryParams<T>, c: &RecoveryCoef<T>, x: &RecoveryIn<T>, dt: T) -> RecoveryOut<T> {
        let impact = match x.acc_norm {
            Some(n) => x.acc_clipped || !(n.finite() && n <= p.impact_acc),
            None => false,
        };
        let onset = impact && !self.impact;
        self.impact = impact;
        let bad = x.acc_clipped || x.acc_norm.is_none() || (impact && p.impacts_untrusted);
        if bad {
            self.hold = c.hold_t;
        } else {
            self.hold = if self.hold.finite() { (self.hold - dt).max(T::zero()) } else { T::zero() };
        }
        let untrusted = bad || self.hold > T::zero();
        let qs = !untrusted && !x.gyro_clipped && x.acc_norm.is_some_and(|n| slow_and_level(p, c, x.rate2, n));
        let mut s = if self.sigma.finite() { self.sigma.max(T::zero()) } else { T::zero() };
        s *= if qs { c.decay_qs } else { c.decay_motion };
        if x.bridged.finite() {
            s += c.rel * x.bridged.abs();
        }
        if onset {
            s += c.impact_sigma;
        }
        if !s.finite() {
            s = T::zero();
        }
        self.sigma = s;
        RecoveryOut {
            acc_untrusted: untrusted,
            impact,
            impact_onset: onset,
            quasi_static: qs,
            sigma: s,
            recovering: s > p.threshold,
        }
    }
}
