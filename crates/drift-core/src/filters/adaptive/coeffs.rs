//! The coefficients of the adaptive filter, derived from its parameters and one `dt`; they
//! are rebuilt only when `dt` changes by more than [`crate::lowpass::DT_REL_TOL`].

use super::magdist::MagLimits;
use super::params::AdaptiveParams;
use crate::lowpass::{gain_from_tau, LpCoef};
use crate::rest::RestCoeffs;
use crate::Real;

/// Coefficients derived from the parameters and one `dt`; recomputed only when `dt`
/// changes, never mutated in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Coeffs<T: Real> {
    /// Per-stage inclination low-pass gain for speed classes L, M, H.
    pub k_acc: [LpCoef<T>; 3],
    pub k_mag: T,
    /// `1 / mag_hard_iron_tau`, 1/s (0 = no forgetting).
    pub hard_iron_inv_tau: T,
    pub rest: RestCoeffs<T>,
    pub mag: MagLimits<T>,
    /// Initial (and largest) offset variance, (rad/s)².
    pub bias_p0: T,
    /// Offset variance growth per step, (rad/s)².
    pub bias_v: T,
    /// Variance of one rest measurement, (rad/s)².
    pub bias_w_rest: T,
    /// Variance of one in-motion measurement, (rad/s)²; infinite = no in-motion update.
    pub bias_w_motion: T,
    /// The same without a magnetometer sample (`bias_sigma_motion_6d`).
    pub bias_w_motion_6d: T,
    /// Variance of one heading-correction measurement, (rad/s)²; infinite = none.
    pub bias_w_mag: T,
    /// `1 / dt`, 1/s (the in-motion offset measurements divide corrections by `dt`).
    pub inv_dt: T,
    /// Inclination low-pass gains while recovering from a bridged clip: `tau_acc / 2^k`
    /// for k = 1..=4, not below `recovery_tau_acc_min`.
    pub k_rec: [LpCoef<T>; RECOVERY_LEVELS],
    /// Heading gains while recovering: `tau_mag / 2^k`, not below `recovery_tau_mag_min`.
    pub k_mag_rec: [T; RECOVERY_LEVELS],
    /// Gain of the clipped-sample fraction's average (`clip_density_tau`).
    pub k_clip_frac: T,
}

/// Halvings of the inclination time constant while recovering.
pub(crate) const RECOVERY_LEVELS: usize = 4;

/// The divisors of those halvings, `2^k` for k = 1..=4 (inclination and heading alike).
const RECOVERY_DIVISORS: [f64; RECOVERY_LEVELS] = [2.0, 4.0, 8.0, 16.0];

/// The offset's standard deviation grows from 0 to this in `bias_forgetting_t` (VQF's
/// definition of `biasForgettingTime`), rad/s: 0.1 °/s.
const BIAS_DRIFT_SIGMA: f64 = 0.1 * core::f64::consts::PI / 180.0;

/// The measurement variance whose steady-state estimate variance is `sigma²` when the
/// variance grows by `v` per step: `σ⁴/v + σ²` (VQF 2023, `biasMotionW`, `biasRestW`).
/// Without growth (`v` = 0) it is `σ²`. `sigma` ≤ 0 gives 0 (the measurement is taken as exact) unless `none_at_zero`, which
/// gives infinity (no update).
fn meas_var<T: Real>(sigma: T, v: T, none_at_zero: bool) -> T {
    if !(sigma.finite() && sigma > T::zero()) {
        return if none_at_zero { T::lit(f64::INFINITY) } else { T::zero() };
    }
    let s2 = sigma * sigma;
    // Without variance growth the filter averages all measurements (P → 0).
    let w = if v > T::zero() { s2 * s2 / v + s2 } else { s2 };
    if w.finite() {
        w
    } else {
        T::lit(f64::MAX)
    }
}

fn inv<T: Real>(tau: T) -> T {
    if tau.finite() && tau > T::zero() {
        T::one() / tau
    } else {
        T::zero()
    }
}

impl<T: Real> Coeffs<T> {
    pub fn new(p: &AdaptiveParams<T>, dt: T) -> Self {
        let scale = |i: usize| if p.motion_gains { p.tau_acc_scale[i] } else { T::one() };
        let z = p.acc_lp_damping;
        let k_acc = [0, 1, 2].map(|i| LpCoef::new(p.tau_acc * scale(i), z, dt));
        let p0 = p.bias_sigma_init * p.bias_sigma_init;
        let d2 = T::lit(BIAS_DRIFT_SIGMA * BIAS_DRIFT_SIGMA);
        let v = d2 * dt * inv(p.bias_forgetting_t);
        Self {
            k_acc,
            k_mag: gain_from_tau(p.tau_mag, dt),
            k_clip_frac: gain_from_tau(p.clip_density_tau, dt),
            hard_iron_inv_tau: {
                let k = T::one() / p.mag_hard_iron_tau;
                if k.finite() && k > T::zero() {
                    k
                } else {
                    T::zero()
                }
            },
            rest: RestCoeffs::new(&p.rest, dt),
            mag: MagLimits {
                k_current: gain_from_tau(p.mag_current_tau, dt),
                k_ref: gain_from_tau(p.mag_ref_tau, dt),
                norm_th: p.mag_norm_th,
                dip_th: p.mag_dip_th,
                new_first_t: p.mag_new_first_t,
                new_t: p.mag_new_t,
                new_min_motion: p.mag_new_min_motion,
                max_rejection_t: p.mag_max_rejection_t,
                min_undisturbed_t: p.mag_min_undisturbed_t,
                late_factor: p.mag_late_factor,
                disturbed_factor: p.mag_disturbed_factor,
            },
            bias_p0: p0,
            bias_v: v,
            bias_w_rest: meas_var(p.bias_sigma_rest, v, false),
            bias_w_motion: meas_var(p.bias_sigma_motion, v, true),
            bias_w_motion_6d: meas_var(p.bias_sigma_motion_6d, v, true),
            bias_w_mag: meas_var(p.bias_sigma_mag, v, true),
            inv_dt: T::one() / dt,
            k_rec: RECOVERY_DIVISORS.map(|f| {
                let floor = if p.recovery_tau_acc_min.finite() { p.recovery_tau_acc_min } else { T::zero() };
                LpCoef::new((p.tau_acc / T::lit(f)).max(floor), z, dt)
            }),
            k_mag_rec: RECOVERY_DIVISORS.map(|f| {
                // A +inf floor gives tau = inf, gain 0: no heading recovery. A NaN or
                // non-positive floor is no floor.
                let floor = if p.recovery_tau_mag_min > T::zero() { p.recovery_tau_mag_min } else { T::zero() };
                let tau = (p.tau_mag / T::lit(f)).max(floor);
                if tau.finite() && tau > T::zero() {
                    gain_from_tau(tau, dt)
                } else {
                    T::zero()
                }
            }),
        }
    }
}
