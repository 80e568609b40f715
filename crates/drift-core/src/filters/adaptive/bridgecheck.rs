//! The bridge check (`bridge_check`, issue 11, docs/sport.md): whether the clipped excess
//! the saturation stage bridged belongs in the orientation is decided by the accelerometer,
//! per clipped stretch, instead of once for all data.
//!
//! Bridging wins where a clip is one bump over the rail (a throw at ±2000 °/s: 22.6° →
//! 10.4° with `bridge_gyro`) and loses where the clipped motion swings back and forth
//! (BROAD at ±300 °/s, 21.5° → 36.5°: the unbridged losses at the two rails largely
//! cancel, the bump's per-interval error does not). Which case a take is in shows in
//! gravity at the next quasi-static moment. From the first sample whose rate the stage
//! changed, the rate the filter does not integrate (the bridged one, or the measured one)
//! is integrated alongside `q_gyr` from the same start with the same offset: `q_alt`. At
//! the first quasi-static sample (the stage's test: slow, `|a| ≈ g`, accelerometer
//! trusted) the orientation turned by `D = q_gyr⁻¹ ⊗ q_alt` (the whole sensor-frame
//! disagreement of the two integrations; the filter's corrections act in the earth frame,
//! on `q_acc` and `delta`, and apply to both alike) is compared with the filter's: if it
//! puts gravity closer to the measured specific force by more than `bridge_check_margin`,
//! `q_gyr` becomes `q_alt` (inclination *and* heading follow the better hypothesis) and the
//! filter integrates the winner's rate from then on. The check then closes; the next
//! changed rate opens a new one. The accelerometer low-pass filter is kept: the samples
//! before the stretch were mapped alike in both hypotheses.
//!
//! Deciding in motion too, by the mean specific force of each frame over a second, was
//! tried and not taken: the decisions are noisy and a wrong one sticks (docs/sport.md).
//!
//! A two-hypothesis test in the spirit of multiple-model estimation (Y. Bar-Shalom, X. R.
//! Li, T. Kirubarajan, Estimation with Applications to Tracking and Navigation, Wiley 2001,
//! ch. 11), decided by the one measurement that is trustworthy after a clip; the offline
//! bridge's scale fit (`saturation::refine`) is its continuous, whole-take counterpart.

use super::state::AdaptiveState;
use crate::quat::small::integrate_small;
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// What the check needs of one step (after the gyroscope step integrated `q_gyr`).
pub(super) struct Input<'a, T: Real> {
    /// `q_gyr` before this step's integration.
    pub q_gyr_before: UnitQuaternion<T>,
    /// The rate integrated, rad/s (offset not removed).
    pub used: &'a Vector3<T>,
    /// The other rate, rad/s (offset not removed).
    pub other: &'a Vector3<T>,
    /// The offset the gyroscope step removed, rad/s.
    pub bias: Vector3<T>,
    /// The specific force of a quasi-static sample (the stage's test) whose accelerometer
    /// is usable and trusted, m/s^2; `None` otherwise.
    pub still_acc: Option<&'a Vector3<T>>,
}

/// One step of the check (`st.check` holds `q_alt` while a check is open; a switch is
/// counted in `st.bridge_switches`).
#[inline(always)]
pub(super) fn step<T: Real>(st: &mut AdaptiveState<T>, x: Input<'_, T>, margin: T, dt: T) {
    let q_alt = match st.check {
        Some(q) => q,
        None if x.other == x.used => return,
        None => x.q_gyr_before,
    };
    let Some(q_alt) = integrate_small(&q_alt, &(x.other - x.bias), dt) else {
        st.check = None;
        return;
    };
    let Some(a) = x.still_acc else {
        st.check = Some(q_alt);
        return;
    };
    st.check = None;
    // Gravity in the pseudo-inertial frame of each hypothesis against the vertical the
    // inclination correction in use says.
    let v = st.q_acc.inverse_transform_vector(&Vector3::z());
    let err_used = angle(&(st.q_gyr * a), &v);
    let err_alt = angle(&(q_alt * a), &v);
    // (A NaN margin or error never switches.)
    if err_alt + margin < err_used {
        st.q_gyr = q_alt;
        st.prefer_bridged = !st.prefer_bridged;
        st.bridge_switches = st.bridge_switches.saturating_add(1);
    }
}

/// Angle between two vectors, rad (atan2 form: exact near 0 and π; 0 for a zero vector).
#[inline(always)]
fn angle<T: Real>(u: &Vector3<T>, v: &Vector3<T>) -> T {
    u.cross(v).norm().atan2(u.dot(v))
}
