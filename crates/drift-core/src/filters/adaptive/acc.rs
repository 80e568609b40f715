//! The accelerometer step (VQF's `updateAcc`): the inclination correction from the
//! accelerometer low-pass filtered in the pseudo-inertial frame (VQF 2023 §3.2), and the
//! gyroscope offset in motion from the corrections (see [`super::bias`]).

use super::coeffs::Coeffs;
use super::gyro::Gyro;
use super::params::AdaptiveParams;
use super::state::AdaptiveState;
use crate::quat::small::{exp_small, renormalize, rotate, rows_xy, tilt_to_vertical, umul};
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// The recovery schedule of one step (the saturation stage reports `recovering`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Recovery {
    /// Index into `Coeffs::k_rec` (the shortened inclination time constant).
    pub level: usize,
    /// The sample is quasi-static (the heading's recovery gains apply there).
    pub quasi_static: bool,
    /// The first quasi-static sample of this recovery (the re-seed).
    pub first: bool,
    /// This first sample also restarts the heading (the uncertainty is at least
    /// `recovery_mag_restart`).
    pub restart_heading: bool,
}

/// Updates `q_acc` (and the offset in motion) from a usable accelerometer sample `acc`;
/// `mag` tells whether the step has a magnetometer sample (the in-motion measurement's
/// variance); `rec` is the recovery schedule while the saturation stage reports one (a
/// shorter time constant, a re-seed at the first quasi-static sample, no in-motion offset
/// update: those corrections are orientation error, not offset). Returns `q_acc ⊗ q_gyr`
/// when it formed it (the magnetometer step reuses it).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn update<T: Real>(
    p: &AdaptiveParams<T>,
    c: &Coeffs<T>,
    st: &mut AdaptiveState<T>,
    acc: &Vector3<T>,
    g: &Gyro<T>,
    mag: bool,
    rec: Option<Recovery>,
    dt: T,
) -> Option<UnitQuaternion<T>> {
    let k = match rec {
        Some(r) => &c.k_rec[r.level.min(c.k_rec.len() - 1)],
        None => &c.k_acc[g.class.index()],
    };
    // Low-pass the accelerometer in the q_gyr frame (VQF §3.2).
    let a_e = rotate(&st.q_gyr, acc);
    // High-impact samples: clip the deviation from the current low-pass value to
    // `acc_reject_th` (a Huber-type limiter). Clipping the deviation vector keeps the filter
    // unbiased for accelerations symmetric about gravity, where dropping samples by |a|
    // would not (see docs/accuracy.md).
    let mut x = a_e;
    if p.acc_rejection && st.acc_lp.started {
        let d = a_e - st.acc_lp.y;
        let dn = d.norm();
        if dn > p.acc_reject_th {
            st.acc_rejected = st.acc_rejected.saturating_add(1);
            x = st.acc_lp.y + d * (p.acc_reject_th / dn);
        }
    }
    // During the first `tau_acc` the low-pass filters average their inputs (VQF's
    // initialisation): the start does not hang on one sample.
    let init = (st.acc_init.1 < p.tau_acc).then(|| {
        st.acc_init.0 = st.acc_init.0.saturating_add(1);
        st.acc_init.1 += dt;
        st.acc_init.0
    });
    let reseed = matches!(rec, Some(r) if r.first);
    if reseed {
        // The pre-clip gravity direction in the q_gyr frame is wrong by the bridging
        // error: start the filter again from this quasi-static sample (docs/sport.md).
        st.rec_seeded = true;
        st.acc_lp.started = false;
        st.rec_avg = (0, T::zero());
    }
    // After a re-seed, the quasi-static samples of the still moment are averaged
    // (`recovery_average_t`); the first in motion ends the mean.
    let still = matches!(rec, Some(r) if r.quasi_static);
    let avg = if still && (reseed || st.rec_avg.0 > 0) && st.rec_avg.1 < p.recovery_average_t {
        st.rec_avg = (st.rec_avg.0.saturating_add(1), st.rec_avg.1 + dt);
        Some(st.rec_avg.0)
    } else {
        st.rec_avg.0 = 0;
        None
    };
    let lp = match (init, avg) {
        (Some(n), _) | (None, Some(n)) => st.acc_lp.average(&x, n),
        (None, None) => st.acc_lp.step(&x, k),
    };
    let n = lp.norm();
    if !(n > T::lit(1e-9) && n.finite()) {
        return None;
    }
    // The smallest rotation that makes the filtered vector vertical (VQF §3.2).
    let a_c = rotate(&st.q_acc, &(lp * (T::one() / n)));
    let e = tilt_to_vertical(&a_c);
    st.q_acc = renormalize(umul(&exp_small(&e), &st.q_acc));
    let q6 = umul(&st.q_acc, &st.q_gyr);
    if p.motion_bias && p.separate_heading {
        // The correction is the drift the remaining offset caused, seen through the same
        // low-pass filter as the accelerometer: -e/dt ≈ LP[R](b − b̂). The Kalman update of
        // bias.rs (VQF 2023 §3.5) with the filtered regressor LP[R] (horizontal rows) and
        // the filtered LP[R b̂], so that a changing estimate is seen through the filter too.
        let (r0, r1) = rows_xy(&q6);
        let b = st.bias.b;
        let rb = Vector3::new(r0.dot(&b), r1.dot(&b), T::zero());
        let (rows, rb) = match init {
            Some(n) => ([st.r_lp[0].average(&r0, n), st.r_lp[1].average(&r1, n)], st.rb_lp.average(&rb, n)),
            None => ([st.r_lp[0].step(&r0, k), st.r_lp[1].step(&r1, k)], st.rb_lp.step(&rb, k)),
        };
        if !g.at_rest && rec.is_none() {
            let inv_dt = c.inv_dt;
            let e0 = -e.x * inv_dt + rb.x - rows[0].dot(&b);
            let e1 = -e.y * inv_dt + rb.y - rows[1].dot(&b);
            let w = if mag { c.bias_w_motion } else { c.bias_w_motion_6d };
            st.bias.measure_motion(&rows, [e0, e1], w, p.bias_clip);
            st.bias.clip(p.bias_clip);
        }
    }
    Some(q6)
}
