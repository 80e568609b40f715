//! The magnetometer step (VQF's `updateMag`): the heading correction about the vertical
//! with magnetic disturbance rejection (VQF 2023 §3.4), or, with `separate_heading` off, a
//! full 3D correction towards the reference field direction.

use super::acc::Recovery;
use super::coeffs::Coeffs;
use super::gyro::Gyro;
use super::params::AdaptiveParams;
use super::state::AdaptiveState;
use crate::quat::small::{atan2_small, exp_small, renormalize, rot_z, rot_z_step, rotate, row_z, wrap};
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Updates the heading (`delta`, `q_delta`) from the field `m` (uT, sensor frame); `g` is
/// what the gyroscope step found and `q6` the `q_acc ⊗ q_gyr` the accelerometer step
/// formed, if any; `rec` the recovery schedule while the saturation stage reports one
/// (shorter time constants, a restart after a large clip, no offset learned). Returns
/// `q_acc ⊗ q_gyr` when still valid (`None` after a 3D correction changed `q_acc`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn update<T: Real>(
    p: &AdaptiveParams<T>,
    c: &Coeffs<T>,
    st: &mut AdaptiveState<T>,
    m: &Vector3<T>,
    g: &Gyro<T>,
    q6: Option<UnitQuaternion<T>>,
    rec: Option<Recovery>,
    dt: T,
) -> Option<UnitQuaternion<T>> {
    let q6m = st.q_acc_gyr(q6);
    let uncorrected = st.mag_cal.in_use.is_none();
    if p.mag_hard_iron && st.mag_cal.update(m, c.hard_iron_inv_tau, p.mag_soft_iron, dt) {
        // The corrected field is a new field: the disturbance detector learns it again; and
        // when it is the first correction and a large one, the heading, which followed a
        // field wrong by up to tens of degrees, converges to it as at the start (averaging
        // it, not trusting one sample).
        st.mag.reference = None;
        if p.fast_start && uncorrected && st.mag_cal.in_use.is_large() {
            st.mag_init_k = T::one();
        }
    }
    // The correction in use (none unless the fit found one, or the offline passes set it).
    let m = st.mag_cal.in_use.apply(m);
    let m_e = rotate(&q6m, &m);
    let norm = m_e.norm();
    let dip = crate::trig::asin((m_e.z / norm).max(-T::one()).min(T::one()));
    let factor = if p.mag_rejection { st.mag.update(norm, dip, g.w.norm(), &c.mag, dt) } else { T::one() };
    st.mag_factor = factor;
    let mut k = c.k_mag * factor;
    if let Some(r) = rec.filter(|r| r.quasi_static) {
        // Recovery from a clip: the heading the clip lost comes back from the field, as
        // the inclination from the accelerometer (`recovery_tau_mag_min`).
        k = k.max(c.k_mag_rec[r.level.min(c.k_mag_rec.len() - 1)] * factor);
        if r.restart_heading {
            // A large clip: the heading is as unknown as at the start; average the field's
            // heading again (`recovery_mag_restart`).
            st.mag_init_k = T::one();
        }
    }
    if st.mag_init_k > T::zero() {
        // Fast start (VQF `updateMag`): the gain is at least 1/N in the N-th step, so the
        // first tau_mag seconds average the field's heading instead of trusting the first
        // sample; unlike VQF, not while the field is rejected as disturbed.
        if factor > T::zero() {
            k = k.max(st.mag_init_k);
        }
        st.mag_init_k = st.mag_init_k / (st.mag_init_k + T::one());
        if st.mag_init_k * p.tau_mag < dt {
            st.mag_init_k = T::zero();
        }
    }
    if p.separate_heading {
        if k == T::zero() {
            // No correction (the field rejected as disturbed): the heading error is not
            // needed, only the renormalisation a zero step makes.
            st.q_delta = rot_z_step(&st.q_delta, T::zero(), false);
            return Some(q6m);
        }
        // err = wrap(atan2(m_e.x, m_e.y) - delta): the heading of the field turned by
        // R_z(delta) (cos/sin of delta from q_delta = R_z(delta)).
        let (qw, qz) = (st.q_delta.w, st.q_delta.k);
        let (cd, sd) = (qw * qw - qz * qz, T::lit(2.0) * qw * qz);
        let err = atan2_small(cd * m_e.x - sd * m_e.y, sd * m_e.x + cd * m_e.y);
        let d = err * k;
        let sum = st.delta + d;
        st.delta = wrap(sum);
        st.q_delta = rot_z_step(&st.q_delta, d, st.delta != sum);
        // Corrections of a recovery are orientation error, not offset.
        if p.mag_bias && p.motion_bias && k > T::zero() && rec.is_none() {
            heading_bias(p, c, st, &q6m, d, k, g.at_rest);
        }
        return Some(q6m);
    }
    // A full 3D correction towards the reference field direction: the magnetometer then
    // also tilts the estimate (lever "separate" off).
    // The reference dip, else the filtered dip; without rejection (the detector does not
    // run) the first sample's field is the reference.
    if !p.mag_rejection && st.mag.reference.is_none() {
        st.mag.reference = Some((norm, dip));
    }
    let dip_ref = match st.mag.reference {
        Some((_, d)) => d,
        None => st.mag.dip.y,
    };
    let (sd, cd) = dip_ref.sin_cos();
    let m9 = st.q_delta * (m_e / norm);
    let r = Vector3::new(T::zero(), cd, sd);
    let ax = m9.cross(&r);
    let sn = ax.norm();
    if sn <= T::lit(1e-12) {
        return Some(q6m);
    }
    let e = ax * (sn.atan2(m9.dot(&r)) / sn * k);
    st.delta = wrap(st.delta + e.z);
    st.q_delta = rot_z(st.delta);
    let eh = st.q_delta.inverse_transform_vector(&Vector3::new(e.x, e.y, T::zero()));
    st.q_acc = renormalize(exp_small(&eh) * st.q_acc);
    None
}

/// The offset in motion from the heading correction `d` (rad) of this step, applied with
/// gain `k` (`bias.rs`): `-d/dt ≈ LP1[R_z](b − b̂)`, with `LP1` the heading loop's own
/// first-order filter (`c_{n+1} = (1 − k) c_n + k r_n dt` for a loop `δ += k·err`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn heading_bias<T: Real>(
    p: &AdaptiveParams<T>,
    c: &Coeffs<T>,
    st: &mut AdaptiveState<T>,
    q6: &UnitQuaternion<T>,
    d: T,
    k: T,
    at_rest: bool,
) {
    let rz = row_z(q6);
    let b = st.bias.b;
    let rzb = rz.dot(&b);
    let lp = &mut st.rz_lp;
    if lp.2 {
        lp.0 += (rz - lp.0) * k;
        lp.1 += (rzb - lp.1) * k;
    } else {
        *lp = (rz, rzb, true);
    }
    let settled =
        !p.mag_rejection || (st.mag.reference.is_some() && !st.mag.disturbed && st.mag.undisturbed_t >= p.tau_mag);
    if settled && !at_rest {
        let (h, hb) = (lp.0, lp.1);
        let e = -d * c.inv_dt + hb - h.dot(&b);
        st.bias.measure_row(&h, e, c.bias_w_mag, p.bias_clip);
        st.bias.clip(p.bias_clip);
    }
}
