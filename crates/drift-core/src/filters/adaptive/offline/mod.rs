//! Offline (whole-take) estimation: the take is recorded first, so the future is known
//! (the setting of Brock & Ohgi 2016, who classify the whole take before compensating).
//!
//! Passes over caller-provided memory (drift-core never allocates):
//!
//! 1. **The offset trajectory, smoothed.** The online filter runs forward and then backward
//!    over the reversed take (negated rates); each pass's Kalman offset filter (VQF 2023
//!    §3.3 at rest, §3.5 in motion; Brock & Ohgi 2016 §3's static calibration at every rest
//!    phase) gives an offset and its variance at every sample, the forward one from the
//!    samples before it, the backward one from those after it. Their inverse-variance
//!    fusion, per axis, is the two-filter smoother of the offset (Fraser & Potter, IEEE TAC
//!    14(4), 1969): no lag, every rest phase weighted by what it measured, the shape of a drifting
//!    offset between rests kept. The backward pass starts from the forward pass's last
//!    offset with a fresh variance. (It replaced the mean raw rate of each rest phase,
//!    interpolated linearly between phases: the same on BROAD in 9D, and better wherever
//!    the offset drifts between rests or the rests are few: sim 3.52 → 3.29°, rates 1.18 →
//!    1.14°, and without a magnetometer sim 4.98 → 3.25°, rates 2.24 → 1.50°;
//!    docs/accuracy.md.) The forward pass also finds the rest phases and fits the
//!    magnetometer's hard iron (`hardiron.rs`), which the later passes use from the first
//!    sample when it fits the whole take.
//! 2. **Forward and backward passes** of the filter with that offset fixed: the backward
//!    pass runs the reversed take with negated rates, so its corrections lag in the other
//!    direction.
//! 3. **Blend**: per sample, a spherical interpolation between the two passes weighted by
//!    inverse relative variance: a pass's heading is less certain the longer it has gone
//!    without a trusted magnetometer correction (magnetic disturbance) and right after it
//!    started. Averaging two estimates whose low-pass lags have opposite signs is the
//!    forward-backward (zero-phase) smoother of a complementary filter (cf. the offline
//!    mode of VQF, Laidig & Seel 2023); the variance weights make it the fixed-interval
//!    smoother of two independent estimates (Fraser & Potter, IEEE TAC 14(4), 1969).
//! 4. **Offset refinement in motion** ([`REFINE_ITERATIONS`] times, only for a take with a
//!    magnetometer): the blended trajectory's rate minus the bias-corrected gyro rate is
//!    the rate the corrections applied; over all motion samples its mean is the offset error the corrections
//!    absorbed (a complementary filter cancels a constant offset error by a constant
//!    correction rate; cf. the in-motion offset estimate of VQF 2023 §3.3, here with the
//!    whole take known). The offset of every motion sample is shifted by that mean and steps
//!    2-3 run again. The estimate is a plain mean (no gain, no window). Without a
//!    magnetometer the heading is never corrected, the residual holds more than the
//!    offset error (BROAD 18 in 6D: a steady 0.08 °/s the shifts never reduce, 0.78° →
//!    5.96°), and the smoothed offset of step 1 is better left alone (6D BROAD 1.69 →
//!    1.38°; a least-squares variant on the horizontal residual was worse at every ridge
//!    tried). A mean above `offline_refine_max` (1 °/s) is the motion's, not an offset (a
//!    clipped gyroscope, fast sport motion): the refinement stops there.
//!
//! `smooth` holds steps 2-3, `offsets` step 4 (and the rest-phase count). Time steps come
//! as a [`Dt`]: fixed, or per sample from timestamps.

use super::filter::Adaptive;
use super::magcal::{Correction, MagCal};
use super::params::AdaptiveParams;
use crate::diagnostics::Diagnostics;
use crate::filter::Init;
use crate::pipeline::Dt;
use crate::sample::{finite3, Sample};
use crate::saturation::SaturationDiagnostics;
use crate::Real;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use offsets::{refine_offsets, rest_phases};
use smooth::{reversed, smooth};

mod offsets;
mod smooth;

/// Caller-provided scratch memory for [`estimate_offline`]: every slice must hold at least
/// as many elements as there are samples (the shortest slice bounds the run).
pub struct OfflineScratch<'a, T: Real> {
    /// Per-sample relative heading variance of the forward pass.
    pub var: &'a mut [T],
    /// Per-sample gyroscope offset, rad/s.
    pub bias: &'a mut [Vector3<T>],
    /// Per-sample rest flag of the first pass.
    pub rest: &'a mut [bool],
}

impl<T: Real> OfflineScratch<'_, T> {
    /// Samples it can hold: the length of its shortest slice.
    pub fn len(&self) -> usize {
        self.var.len().min(self.bias.len()).min(self.rest.len())
    }

    /// `true` when it holds no sample.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What [`estimate_offline`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct OfflineReport {
    /// Samples processed (the shortest of the input, output, scratch slices and a
    /// per-sample `dt`).
    pub n: usize,
    /// Rest phases the forward pass found (each measures the offset).
    pub rest_phases: usize,
    /// The first sample the forward pass had started at (see [`crate::RunReport::start`]).
    pub start: Option<usize>,
    /// The counters of the first forward pass (the online filter over the whole take).
    pub diagnostics: Diagnostics,
    /// Its saturation stage's counters (all zero without the stage).
    pub saturation: SaturationDiagnostics,
    /// Its bridge-check switches.
    pub bridge_switches: u32,
}

/// Offline estimate over a whole take with time steps `dt`: writes one orientation
/// (sensor → ENU) per sample into `out`. `params` are the online filter's; `init` starts
/// the forward passes, the backward pass starts from the forward pass's last orientation.
pub fn estimate_offline<T: Real>(
    params: &AdaptiveParams<T>,
    init: Init<T>,
    samples: &[Sample<T>],
    dt: Dt<'_, T>,
    scratch: &mut OfflineScratch<'_, T>,
    out: &mut [UnitQuaternion<T>],
) -> OfflineReport {
    estimate_offline_refined(params, init, samples, dt, scratch, out, REFINE_ITERATIONS)
}

/// `out` holds the forward pass's offset variances per axis until step 2 writes the
/// orientations there (no scratch memory of its own for them).
fn stash<T: Real>(slot: &mut UnitQuaternion<T>, v: Vector3<T>) {
    *slot = UnitQuaternion::new_unchecked(Quaternion::new(T::zero(), v.x, v.y, v.z));
}

/// What [`stash`] put into `slot`.
fn stashed<T: Real>(slot: &UnitQuaternion<T>) -> Vector3<T> {
    slot.as_ref().imag()
}

/// Offset refinements [`estimate_offline`] runs (step 4 of the module docs): each costs one
/// forward and one backward pass. Three, the best of 0-4 and 6 on the tuning half of BROAD
/// (docs/accuracy.md; more iterations start fitting the corrections' noise).
pub const REFINE_ITERATIONS: usize = 3;

/// [`estimate_offline`] with `refine` offset refinements (0 = the forward/backward blend
/// with the rest-phase offsets only; the ablation of docs/accuracy.md).
pub fn estimate_offline_refined<T: Real>(
    params: &AdaptiveParams<T>,
    init: Init<T>,
    samples: &[Sample<T>],
    dt: Dt<'_, T>,
    scratch: &mut OfflineScratch<'_, T>,
    out: &mut [UnitQuaternion<T>],
    refine: usize,
) -> OfflineReport {
    let n = dt.limit(samples.len()).min(out.len()).min(scratch.len());
    let (samples, out) = (&samples[..n], &mut out[..n]);
    let (var, bias, rest) = (&mut scratch.var[..n], &mut scratch.bias[..n], &mut scratch.rest[..n]);
    if n == 0 {
        return OfflineReport::default();
    }

    // 1. The online offset trajectory forward (and the rest phases) ...
    let mut f = Adaptive::new(*params, init);
    let mut start = None;
    for (i, ((s, b), r)) in samples.iter().zip(bias.iter_mut()).zip(rest.iter_mut()).enumerate() {
        let step = f.update(s, dt.at(i));
        if start.is_none() && step.starts() {
            start = Some(i);
        }
        *b = f.bias();
        *r = f.at_rest();
        stash(&mut out[i], f.bias_variances());
    }
    let diagnostics = f.diagnostics();
    let (saturation, bridge_switches) = (f.saturation_diagnostics(), f.bridge_switches());
    // The magnetometer correction the whole take gave: every later pass uses it from the first
    // sample on if it fits the whole take; otherwise (a magnet carried for a while: a hard
    // iron only while it is carried) none (simulated takes with a magnet carried 20 s a
    // minute: 3.23° without, 4.23° with the final offset throughout, 4.43° with each pass
    // fitting its own).
    let mag_cal = f.mag_correction();
    let whole_take = !mag_cal.is_none() && MagCal::fits_take(&mag_cal, samples);
    let mag_cal = if whole_take { mag_cal } else { Correction::default() };
    // ... and the offset backward, fused with the forward one by inverse variance per axis
    // (a vertical axis of a 6D take is observed in motion only while it is tilted: one pass
    // may know it well where the other does not). The backward pass starts from the
    // forward pass's last offset, as uncertain as a fresh start (so the fusion does not
    // count the forward pass twice): BROAD 9D unchanged, sim 3.34 → 3.29°, rates 1.15 →
    // 1.14°, 6D sim 3.28 → 3.25°, rates 1.56 → 1.50°.
    let mut g = Adaptive::new(*params, Init::Given(f.quaternion()));
    g.set_bias(-f.bias(), params.bias_sigma_init);
    for i in (0..n).rev() {
        let (s, j) = reversed(samples, i);
        g.update(&s, dt.at(j));
        let (vf, vb, back) = (stashed(&out[i]), g.bias_variances(), -g.bias());
        let mut fused = bias[i];
        for a in 0..3 {
            let w = vf[a] / (vf[a] + vb[a]);
            let w = if w.finite() { w.max(T::zero()).min(T::one()) } else { T::lit(0.5) };
            fused[a] += (back[a] - bias[i][a]) * w;
        }
        if finite3(&fused) {
            bias[i] = fused;
        }
    }
    let phases = rest_phases(rest);

    if !params.rest_bias {
        // The offsets then come from the online trajectory alone: refine over the whole take.
        rest.iter_mut().for_each(|r| *r = false);
    }

    // 2./3. Forward and backward passes with the offset fixed, blended; 4. refinements.
    let mut fixed = *params;
    fixed.rest_bias = false;
    fixed.motion_bias = false;
    fixed.fast_start = false;
    fixed.saturation_stage = params.saturation_stage && params.offline_saturation_stage;
    fixed.bridge_check = params.bridge_check && params.offline_bridge_check;
    fixed.tau_mag = params.offline_tau_mag;
    fixed.mag_disturbed_factor = params.offline_mag_disturbed_factor;
    fixed.mag_hard_iron = false;
    smooth(&fixed, init, samples, bias, var, out, dt, mag_cal);
    let refine = if samples.iter().any(|s| s.mag.is_some()) { refine } else { 0 };
    for _ in 0..refine {
        if !refine_offsets(samples, rest, out, bias, dt, params.offline_refine_max) {
            break;
        }
        smooth(&fixed, init, samples, bias, var, out, dt, mag_cal);
    }
    OfflineReport { n, rest_phases: phases, start, diagnostics, saturation, bridge_switches }
}
