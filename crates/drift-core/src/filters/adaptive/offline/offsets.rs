//! Step 4 of the offline estimate: the offset's refinement in motion from the blended
//! trajectory (and the count of rest phases for the report).

use crate::pipeline::Dt;
use crate::sample::{finite3, Sample};
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Step 4: shifts the offset of every motion sample (not `rest`) by the mean over all of
/// them of `ω_est - (ω_gyr - b)`, where `ω_est` is the rate of the blended trajectory `out`
/// in the sensor frame, `2·log(q_{i-1}^* ⊗ q_i) / dt` (the forward step i integrates
/// sample i's rate). A constant offset error `e` leaves the corrections turning the
/// estimate at `-e` on average, so `b ← b - mean` removes it. One mean over the whole
/// take's motion (not one per stretch between rests: 1.38 vs 1.37 on all twelve trials,
/// 1.010 vs 0.998 on the tuning half) is the offset the gyroscope shows in motion but not
/// at rest; the rest-phase interpolation keeps its shape. Non-finite residuals are left
/// out.
///
/// A mean above `max` (rad/s) is not an offset the corrections absorbed but the motion's
/// own (fast sport motion, where the passes disagree and their blend turns, or a clipped
/// gyroscope): nothing is shifted and `false` is returned, which ends the refinement.
/// Measured (first iteration, norm): at most 0.2 °/s on every BROAD, sim and rates take
/// (a stationary magnet, 29, has the largest), 1.4 °/s on the simulated foot sprint, 2 °/s
/// on BROAD 07 clipped at 500 °/s (docs/sport.md).
pub(super) fn refine_offsets<T: Real>(
    samples: &[Sample<T>],
    rest: &[bool],
    out: &[UnitQuaternion<T>],
    bias: &mut [Vector3<T>],
    dt: Dt<'_, T>,
    max: T,
) -> bool {
    let (mut sum, mut k) = (Vector3::zeros(), 0usize);
    for (i, s) in samples.iter().enumerate().skip(1) {
        if rest[i] || !finite3(&s.gyr) {
            continue;
        }
        let inv_dt = T::one() / dt.at(i);
        let r = (out[i - 1].inverse() * out[i]).scaled_axis() * inv_dt - (s.gyr - bias[i]);
        if finite3(&r) {
            sum += r;
            k += 1;
        }
    }
    if k == 0 {
        return false;
    }
    let mean = sum / T::lit(k as f64);
    if !(finite3(&mean) && mean.norm() <= max) {
        return false;
    }
    bias.iter_mut().zip(rest).filter(|(_, r)| !**r).for_each(|(b, _)| *b -= mean);
    true
}

/// The rest phases (runs of `rest`).
pub(super) fn rest_phases(rest: &[bool]) -> usize {
    rest.iter().zip(core::iter::once(&false).chain(rest)).filter(|(r, prev)| **r && !**prev).count()
}
