//! Steps 2 and 3 of the offline estimate: the forward and backward passes with the offset
//! fixed, blended by inverse relative heading variance.

use super::super::filter::Adaptive;
use super::super::magcal::Correction;
use super::super::params::AdaptiveParams;
use crate::filter::Init;
use crate::pipeline::Dt;
use crate::sample::{dt_ok, Sample};
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Steps 2 and 3: the forward pass writes `out` and `var`, the backward pass blends into
/// `out`. All slices have the same non-zero length. Both passes apply the magnetometer
/// correction `mag_cal` to every field sample.
#[allow(clippy::too_many_arguments)]
pub(super) fn smooth<T: Real>(
    fixed: &AdaptiveParams<T>,
    init: Init<T>,
    samples: &[Sample<T>],
    bias: &[Vector3<T>],
    var: &mut [T],
    out: &mut [UnitQuaternion<T>],
    dt: Dt<'_, T>,
    mag_cal: Correction<T>,
) {
    let n = samples.len();
    let fixed = *fixed;
    let tau = if fixed.tau_mag > T::zero() { fixed.tau_mag } else { T::one() };
    // The clip term needs the field: without it the backward pass's heading is the forward
    // pass's end, and switching passes around each clip moves the heading (sport suite 6D,
    // `offline_clip_blend` 10: 16.66° → 17.37°, docs/sport.md).
    let clip = if samples.iter().any(|s| s.mag.is_some()) { fixed.offline_clip_blend } else { T::zero() };
    let mut f = Adaptive::new(fixed, init);
    f.set_mag_correction(mag_cal);
    let mut first_ref = None;
    let mut conf = Confidence::new(tau, clip);
    for (i, (((s, b), o), v)) in samples.iter().zip(bias.iter()).zip(out.iter_mut()).zip(var.iter_mut()).enumerate() {
        f.set_bias(*b, T::zero());
        f.update(s, dt.at(i));
        *o = f.quaternion();
        *v = conf.step(&f, dt.at(i));
        if first_ref.is_none() {
            first_ref = f.mag_reference();
        }
    }
    // The backward pass starts where the forward pass ended and with the field reference
    // the forward pass learned first (the end of a take may be magnetically disturbed: a
    // magnet left in place must not become the reference); each of its orientations is
    // blended into `out` as soon as it is known.
    let mut g = Adaptive::new(fixed, Init::Given(out[n - 1]));
    g.set_mag_correction(mag_cal);
    g.set_mag_reference(first_ref);
    let mut conf = Confidence::new(tau, clip);
    for i in (0..n).rev() {
        let (s, j) = reversed(samples, i);
        // That step lasted dt[j] (the time from sample i to sample j = i + 1).
        g.set_bias(-bias[j], T::zero());
        g.update(&s, dt.at(j));
        let vb = conf.step(&g, dt.at(j));
        // 3. Inverse-variance blend of the two passes.
        let w = var[i] / (var[i] + vb);
        let w = if w.finite() { w } else { T::lit(0.5) };
        let qb = g.quaternion();
        match out[i].try_slerp(&qb, w, T::lit(1e-9)) {
            Some(q) => out[i] = q,
            None if w > T::lit(0.5) => out[i] = qb,
            None => {}
        }
    }
}

/// Sample `i` of the reversed take and the index `j` whose rate it carries: stepping from
/// t_{i+1} back to t_i integrates the rate of sample i+1 (the one that took t_i to t_{i+1}
/// forward), negated, then corrects with sample i. `i` must be in range.
pub(super) fn reversed<T: Real>(samples: &[Sample<T>], i: usize) -> (Sample<T>, usize) {
    let j = (i + 1).min(samples.len() - 1);
    (Sample { gyr: -samples[j].gyr, acc: samples[i].acc, mag: samples[i].mag }, j)
}

/// A pass's relative variance: the heading's grows linearly with the time since the heading
/// was last corrected by a trusted field, `1 + age / tau`, and is inflated while the pass
/// has only just started, by `1 / (1 - exp(-t / tau))`. Linear in age, the inverse-variance
/// blend of a forward and a backward pass cancels a constant-rate heading drift across a
/// disturbed stretch exactly (the forward error grows as r·age_f, the backward one as
/// -r·age_b). The saturation stage's uncertainty of a clipped angle adds
/// `(offline_clip_blend · σ / σ₀)²`, so that the pass that has not crossed the clip yet
/// carries the orientation until the other has recovered.
struct Confidence<T: Real> {
    age: T,
    run: T,
    inv_tau: T,
    /// `offline_clip_blend` (0 when not finite or negative).
    clip: T,
}

impl<T: Real> Confidence<T> {
    fn new(tau: T, clip: T) -> Self {
        let clip = if clip.finite() && clip > T::zero() { clip } else { T::zero() };
        Self { age: T::zero(), run: T::zero(), inv_tau: T::one() / tau, clip }
    }

    /// One step of `dt` s (a bad `dt`, which the filter skipped, adds no time).
    fn step(&mut self, f: &Adaptive<T>, dt: T) -> T {
        let dt = if dt_ok(dt) { dt } else { T::zero() };
        self.run += dt;
        if f.heading_factor() >= T::one() {
            self.age = T::zero();
        } else {
            self.age += dt;
        }
        let a = self.age * self.inv_tau;
        let start = T::one() - (-self.run * self.inv_tau).exp();
        let u = self.clip * f.clip_uncertainty();
        (T::one() + a) / start.max(T::lit(1e-6)) + u * u
    }
}
