//! The online adaptive filter: one `update` per sample, split as VQF splits it (Laidig &
//! Seel 2023; dlaidig/vqf `updateGyr`, `updateAcc`, `updateMag`) into the gyroscope step
//! ([`super::gyro`]), the accelerometer step ([`super::acc`]) and the magnetometer step
//! ([`super::mag`]).

use super::coeffs::Coeffs;
use super::magcal::Correction;
use super::params::AdaptiveParams;
use super::state::AdaptiveState;
use super::{acc, bridgecheck, gyro, mag};
use crate::diagnostics::{SkipReason, Step};
use crate::filter::{fqa_start, impl_filter, shared_methods, Init, StateError};
use crate::lowpass::same_dt;
use crate::quat::small::mul_z;
use crate::sample::{dt_ok, finite3, Sample};
use crate::saturation::{up_in_sensor, SaturationDiagnostics, StageCoef};
use crate::Real;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// The adaptive orientation filter: VQF's inclination and heading corrections (Laidig &
/// Seel, Information Fusion 91, 2023), gyroscope offset at every rest phase and in motion,
/// magnetic disturbance rejection; Brock & Ohgi 2016's speed classes as an option. `no_std`,
/// no allocation, `f32` and `f64`, no panics on any input. Its offline (whole-take) entry
/// point is [`crate::advanced::estimate_offline`].
///
/// ```
/// use drift_core::{Adaptive, Sample};
/// # let (g, a, m) = ([0.0f32, 0.0, 0.1], [0.0, 0.0, 9.81], [0.0, 20.0, -40.0]);
/// # let dt = 0.01;
/// let mut f = Adaptive::<f32>::default(); // the one tuned parameter set, FQA start
/// f.update(&Sample::marg(g, a, m), dt);
/// let [w, x, y, z] = f.wxyz();
/// let offset = f.bias(); // gyroscope offset estimate, rad/s
/// # assert!((w * w + x * x + y * y + z * z - 1.0).abs() < 1e-5 && offset.norm() < 1.0);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Adaptive<T: Real> {
    params: AdaptiveParams<T>,
    init: Init<T>,
    coeffs: Coeffs<T>,
    /// Times the coefficients were derived (a test watches that dt jitter does not rebuild
    /// them every sample).
    pub(crate) rebuilds: u32,
    /// The saturation stage's coefficients (its state is in `state`).
    sat_coef: StageCoef<T>,
    state: AdaptiveState<T>,
}

impl<T: Real> Adaptive<T> {
    /// A filter with `params`, starting as `init` says.
    pub fn new(params: AdaptiveParams<T>, init: Init<T>) -> Self {
        let dt = T::lit(1.0 / 100.0);
        Self {
            params,
            init,
            coeffs: Coeffs::new(&params, dt),
            rebuilds: 0,
            sat_coef: StageCoef::default(),
            state: AdaptiveState::fresh(&params, &init),
        }
    }

    /// One step with sample `s` taken `dt` seconds after the previous one.
    #[inline]
    pub fn update(&mut self, s: &Sample<T>, dt: T) -> Step {
        let step = self.step(s, dt);
        self.state.diag.record(step, s.mag.is_some());
        step
    }

    /// Current orientation, sensor → ENU.
    #[inline]
    pub fn quaternion(&self) -> UnitQuaternion<T> {
        self.state.q
    }

    /// Back to the start given to [`Self::new`] (counters cleared).
    pub fn reset(&mut self) {
        self.state = AdaptiveState::fresh(&self.params, &self.init);
    }

    /// Replaces the state (resume a saved run); refuses a state with a quaternion that
    /// cannot be normalised or any non-finite value.
    pub fn set_state(&mut self, s: AdaptiveState<T>) -> Result<(), StateError> {
        self.state = s.validated()?;
        if self.state.coeff_dt > T::zero() {
            self.coeffs = Coeffs::new(&self.params, self.state.coeff_dt);
        }
        Ok(())
    }

    shared_methods!(AdaptiveParams<T>, AdaptiveState<T>);

    /// Current gyroscope offset estimate, rad/s, sensor frame.
    pub fn bias(&self) -> Vector3<T> {
        self.state.bias.b
    }

    /// The magnetometer's hard-iron offset in use, uT, sensor frame (subtracted from every
    /// field sample; zero until the fit passes its tests, and without `mag_hard_iron`).
    pub fn mag_offset(&self) -> Vector3<T> {
        self.state.mag_cal.in_use.offset
    }

    /// The magnetometer's soft-iron matrix in use (symmetric; applied to every field sample
    /// after the offset; the identity until the ellipsoid fit passes its tests, and without
    /// `mag_soft_iron`).
    pub fn mag_soft_iron(&self) -> Matrix3<T> {
        self.state.mag_cal.in_use.soft.unwrap_or_else(Matrix3::identity)
    }

    /// The magnetometer correction in use (offset, soft iron, radius).
    pub(crate) fn mag_correction(&self) -> Correction<T> {
        self.state.mag_cal.in_use
    }

    /// Fixes the magnetometer correction in use (the offline passes, with `mag_hard_iron`
    /// off, use the first pass's final fit from the start).
    pub(crate) fn set_mag_correction(&mut self, c: Correction<T>) {
        if c.is_finite() {
            self.state.mag_cal.in_use = c;
        }
    }

    /// The variances of the offset estimate per sensor axis, (rad/s)² (the diagonal of its
    /// covariance): how far the offline passes trust this pass's offset on each axis.
    pub(crate) fn bias_variances(&self) -> Vector3<T> {
        let p = &self.state.bias.p;
        Vector3::new(p[0], p[3], p[5])
    }

    /// Sets the gyroscope offset estimate (rad/s) and its standard deviation (rad/s) (the
    /// offline passes fix it this way).
    pub(crate) fn set_bias(&mut self, b: Vector3<T>, sigma: T) {
        if finite3(&b) && sigma.finite() {
            self.state.bias.b = b;
            self.state.bias.p = super::bias::Bias::isotropic(sigma * sigma);
        }
    }

    /// The learned magnetic reference `(norm uT, dip rad)`, if any.
    pub(crate) fn mag_reference(&self) -> Option<(T, T)> {
        self.state.mag.reference
    }

    /// Sets the magnetic reference `(norm uT, dip rad)` (one learned by another pass).
    pub(crate) fn set_mag_reference(&mut self, reference: Option<(T, T)>) {
        if reference.is_none_or(|(n, d)| n.finite() && d.finite() && n > T::zero()) {
            self.state.mag.reference = reference;
        }
    }

    /// The saturation stage's counters (clipped gyroscope and accelerometer samples,
    /// intervals, bridged samples, impacts); all zero without `saturation_stage`.
    pub fn saturation_diagnostics(&self) -> SaturationDiagnostics {
        self.state.sat.diag
    }

    /// Times the bridge check (`bridge_check`) switched the orientation to the other
    /// hypothesis (bridged or measured rate over a clipped stretch).
    pub fn bridge_switches(&self) -> u32 {
        self.state.bridge_switches
    }

    /// The saturation counters and bridge-check switches the reports carry; `None` without
    /// `saturation_stage`.
    pub(crate) fn clipping(&self) -> Option<(SaturationDiagnostics, u32)> {
        self.params.saturation_stage.then(|| (self.saturation_diagnostics(), self.bridge_switches()))
    }

    /// The saturation stage's uncertainty of the clipped angle, rad, relative to its
    /// recovery threshold (0 without the stage or a usable threshold).
    pub(crate) fn clip_uncertainty(&self) -> T {
        let th = self.params.saturation.recovery.threshold;
        let r = self.state.sat.recovery.sigma / th;
        if self.params.saturation_stage && r.finite() && r > T::zero() {
            r
        } else {
            T::zero()
        }
    }

    /// `true` while the rest detector reports rest.
    pub fn at_rest(&self) -> bool {
        self.state.rest.at_rest
    }

    /// `true` while the field disagrees with the learned reference.
    pub fn mag_disturbed(&self) -> bool {
        self.state.mag.disturbed
    }

    /// The factor (0..1) the last magnetometer step multiplied the heading gain by: 1 when
    /// the field was trusted, 0 while the correction is paused by a disturbance.
    pub fn heading_factor(&self) -> T {
        self.state.mag_factor
    }

    #[inline(always)]
    fn step(&mut self, s: &Sample<T>, dt: T) -> Step {
        if !dt_ok(dt) {
            return Step::Skipped(SkipReason::BadDt);
        }
        if !self.state.started {
            let st = &mut self.state;
            let step = fqa_start(&mut st.q, &mut st.started, s);
            if st.started {
                st.q_gyr = st.q;
            }
            if let Some(step) = step {
                return step;
            }
        }
        if !finite3(&s.gyr) {
            return Step::Skipped(SkipReason::BadGyro);
        }
        if !same_dt(self.state.coeff_dt, dt) {
            self.coeffs = Coeffs::new(&self.params, dt);
            self.state.coeff_dt = dt;
            self.rebuilds = self.rebuilds.saturating_add(1);
        }
        // A sample inside the physical envelope cannot make the state non-finite (from any
        // state the filter reaches by its updates: `inside_the_envelope_no_step_fails`,
        // tests/adaptive.rs), so only the others pay for a rollback point (a tenth of the step).
        let saved = (!within_envelope(s, dt)).then(|| {
            let window = self.params.motion_gains.then_some(self.state.window);
            (self.state.rollback_point(), window)
        });
        let step = self.step_running(s, dt);
        let st = &self.state;
        let ok =
            st.q.coords.iter().all(|v| v.finite()) && finite3(&st.bias.b) && st.delta.finite() && finite3(&st.acc_lp.y);
        if ok && !matches!(step, Step::Skipped(_)) {
            return step;
        }
        match saved {
            // A skipped step leaves the state as it was (its rest detector and low-pass
            // filters included), whatever part of it ran; the counters record the skip.
            Some((saved, window)) => {
                self.state.roll_back(saved);
                if let Some(w) = window {
                    self.state.window = w;
                }
            }
            // Not reached from a fresh start; a state given to `set_state` with values near
            // overflow may: the filter starts again (counters kept).
            None => {
                let diag = self.state.diag;
                self.state = AdaptiveState::fresh(&self.params, &self.init);
                self.state.diag = diag;
            }
        }
        Step::Skipped(SkipReason::NonFiniteResult)
    }

    #[inline(always)]
    fn step_running(&mut self, s: &Sample<T>, dt: T) -> Step {
        let (p, c, st) = (&self.params, &self.coeffs, &mut self.state);
        let v = s.validity();
        // 0. Saturation (issue 11, docs/sport.md): clipping found and counted, the recovery
        // schedule while the clipped angle makes the orientation uncertain, optionally the
        // bridged rate and the clipped accelerometer samples held out.
        let mut acc_trusted = true;
        let mut rec = None;
        let bridged;
        let raw = s;
        let mut s = s;
        // The bridge check's other rate and whether the sample is still.
        let mut check = None;
        if p.saturation_stage {
            let q = st.q;
            let b = self.sat_coef.step(&p.saturation, &mut st.sat, s, dt, move || Some(up_in_sensor(&q)));
            // Where the accelerometer clips often, its samples have lost part of the
            // specific force and no longer average to gravity: while the gyroscope is
            // trusted it carries the inclination alone (`skip_clipped_acc`); while
            // recovering from a gyroscope clip the accelerometer is the only source.
            if p.skip_clipped_acc {
                let any = b.acc_clipped.iter().any(|&x| x);
                if any || st.acc_clip_frac != T::zero() {
                    // (At 0 with nothing clipped the average stays 0.)
                    let clipped = if any { T::one() } else { T::zero() };
                    st.acc_clip_frac += (clipped - st.acc_clip_frac) * c.k_clip_frac;
                }
                let dense = st.acc_clip_frac >= p.skip_clipped_acc_density;
                acc_trusted = !(dense && (p.skip_clipped_acc_recovering || !b.recovering));
            }
            if p.rearm_recovery && b.quasi_static && !st.prev_quasi_static {
                // A new still moment: a re-seed of its own (the last one may have come from
                // a moment mid-swing, or before another clip).
                st.rec_seeded = false;
            }
            st.prev_quasi_static = b.quasi_static;
            if b.recovering {
                let first = b.quasi_static && !st.rec_seeded;
                let restart_heading = first && b.uncertainty >= p.recovery_mag_restart;
                let level = recovery_level(b.uncertainty, p);
                rec = Some(acc::Recovery { level, quasi_static: b.quasi_static, first, restart_heading });
            } else {
                st.rec_seeded = false;
            }
            // With the bridge check, the rate that won the last check is integrated.
            let use_bridged = if p.bridge_check { st.prefer_bridged } else { p.bridge_gyro };
            if use_bridged {
                bridged = Sample { gyr: b.gyr, acc: s.acc, mag: s.mag };
                s = &bridged;
            }
            // The check runs while one is open or when the stage changed the rate.
            if p.bridge_check && (st.check.is_some() || b.gyr != raw.gyr) {
                let other = if use_bridged { raw.gyr } else { b.gyr };
                check = Some((other, b.quasi_static, st.q_gyr));
            }
        }
        // 1. Gyroscope: rest detection, the offset at rest, the speed class, strapdown.
        let Some(g) = gyro::update(p, c, st, s, dt) else {
            return Step::Skipped(SkipReason::NonFiniteResult);
        };
        if let Some((other, quasi_static, q_gyr_before)) = check {
            // 1b. Which of the two rates kept the inclination (`bridge_check`).
            let x = bridgecheck::Input {
                q_gyr_before,
                used: &s.gyr,
                other: &other,
                bias: s.gyr - g.w,
                still_acc: (quasi_static && v.acc && acc_trusted).then_some(&s.acc),
            };
            bridgecheck::step(st, x, p.bridge_check_margin, dt);
        }
        let mut step = Step::GyroOnly;
        // q_acc ⊗ q_gyr for the current q_acc, once formed.
        let mut q6 = None;
        if v.acc {
            // 2. Accelerometer: inclination and the offset in motion (not from a clipped
            // accelerometer sample).
            step = Step::ImuOnly;
            if acc_trusted {
                q6 = acc::update(p, c, st, &s.acc, &g, v.mag, rec, dt);
            }
        }
        if let (true, Step::ImuOnly, Some(m)) = (v.mag, step, s.mag) {
            // 3. Magnetometer: heading, with disturbance rejection.
            step = Step::Full;
            q6 = mag::update(p, c, st, &m, &g, q6, rec, dt);
        }
        // q_acc is renormalised where it changes; q6 = q_acc ⊗ q_gyr is formed once.
        st.q = mul_z(&st.q_delta, &st.q_acc_gyr(q6));
        step
    }
}

/// Largest angular rate (rad/s, per axis), specific force (m/s², per axis), field (uT, per
/// axis) and step (s) of the envelope inside which a step needs no rollback point: far
/// beyond any sensor (57 000 °/s, 1000 g, 200 times the earth's field) and far below
/// overflow in `f32`.
const ENVELOPE: [f64; 4] = [1e3, 1e4, 1e4, 1.0];

/// `s` and `dt` inside [`ENVELOPE`] (NaN is outside).
#[inline(always)]
fn within_envelope<T: Real>(s: &Sample<T>, dt: T) -> bool {
    let inside = |v: &Vector3<T>, m: f64| v.iter().all(|x| x.abs() <= T::lit(m));
    inside(&s.gyr, ENVELOPE[0])
        && inside(&s.acc, ENVELOPE[1])
        && s.mag.as_ref().is_none_or(|m| inside(m, ENVELOPE[2]))
        && dt <= T::lit(ENVELOPE[3])
}

/// Index into `Coeffs::k_rec` for the stage's uncertainty `sigma` (rad): the largest `k`
/// with `2^(k+1) ≤ 1 + σ/σ₀` (σ₀ the recovery threshold), at least 0, at most the last.
#[inline]
fn recovery_level<T: Real>(sigma: T, p: &AdaptiveParams<T>) -> usize {
    let th = p.saturation.recovery.threshold;
    let r = if th.finite() && th > T::zero() { T::one() + sigma / th } else { T::lit(f64::INFINITY) };
    [4.0, 8.0, 16.0].iter().filter(|&&f| r >= T::lit(f)).count()
}

impl_filter!(Adaptive, AdaptiveParams<T>, AdaptiveState<T>);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jittered_dt_does_not_rebuild_coefficients_every_sample() {
        // Timestamps rounded to the microsecond at ~285 Hz: dt jitters by ±0.03 %.
        let mut f = Adaptive::<f64>::default();
        let mut t_prev = 0.0f64;
        for i in 1..=2000 {
            let t = ((i as f64 / 285.0) * 1e6).round() / 1e6;
            let dt = t - t_prev;
            t_prev = t;
            f.update(&Sample::marg([0.01, 0.0, 0.02], [0.0, 0.0, 9.81], [0.0, 20.0, -40.0]), dt);
        }
        assert_eq!(f.diagnostics().updates, 2000);
        assert_eq!(f.rebuilds, 1, "coefficients are derived once for the stream's step");
        // A real change of rate rebuilds them.
        for _ in 0..10 {
            f.update(&Sample::imu([0.0; 3], [0.0, 0.0, 9.81]), 0.01);
        }
        assert_eq!(f.rebuilds, 2);
    }
}
