//! The online saturation stage: raw sample in, corrected gyroscope plus flags out.

use super::bridge::{AxisBridge, BridgeCoef, Phase, FIT_MAX, FIT_MIN};
use super::centripetal::{solve, LeverState};
use super::detect::{quiet_step, sensor_step, AxisClip, ClipCounts, RailCoef, RailState};
use super::params::SaturationParams;
use super::recovery::{slow_and_level, RecoveryCoef, RecoveryIn, RecoveryState};
use crate::quat::integrate_exact;
use crate::sample::{dt_ok, finite3, usable3, Sample};
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Counters of the stage; `Copy`, cheap to read at any time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SaturationDiagnostics {
    /// Gyroscope clipping.
    pub gyro: ClipCounts,
    /// Accelerometer clipping.
    pub acc: ClipCounts,
    /// Samples whose rate was bridged (a clipped gyroscope axis).
    pub bridged: u32,
    /// Bridged samples estimated from the centripetal acceleration.
    pub centripetal: u32,
    /// Clipped intervals closed with a catch-up (per axis).
    pub catch_ups: u32,
    /// Impact onsets (`|a|` above the impact threshold or a clipped accelerometer).
    pub impacts: u32,
    /// Samples whose accelerometer is untrusted.
    pub acc_untrusted: u32,
    /// Samples passed through untouched: `dt` unusable or gyroscope non-finite.
    pub skipped: u32,
}

/// State of [`Saturation`]: everything that changes per sample; `Copy`, so a run can be
/// saved and resumed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SaturationState<T: Real> {
    /// Gyroscope rail detection.
    pub gyro_rails: RailState<T>,
    /// Accelerometer rail detection.
    pub acc_rails: RailState<T>,
    /// Per-axis bridges.
    pub axes: [AxisBridge<T>; 3],
    /// Lever least squares.
    pub lever: LeverState<T>,
    /// Recovery signal.
    pub recovery: RecoveryState<T>,
    /// Previous raw gyroscope sample when none of its axes was clipped (for `ω̇`).
    pub prev_gyr: Option<Vector3<T>>,
    /// The stage's own integration of its output rate (sensor → an arbitrary fixed frame):
    /// carries a catch-up into the current sensor frame (`saturation::bridge`). Only the
    /// rotation between the samples of one clipped interval and its catch-up matters, so it
    /// is integrated only while an axis is clipped or waits for its catch-up, and is the
    /// identity otherwise (no trigonometry per sample while nothing clips).
    pub frame: UnitQuaternion<T>,
    /// Counters.
    pub diag: SaturationDiagnostics,
}

impl<T: Real> Default for SaturationState<T> {
    fn default() -> Self {
        Self {
            gyro_rails: RailState::default(),
            acc_rails: RailState::default(),
            axes: [AxisBridge::default(); 3],
            lever: LeverState::default(),
            recovery: RecoveryState::default(),
            prev_gyr: None,
            frame: UnitQuaternion::identity(),
            diag: SaturationDiagnostics::default(),
        }
    }
}

/// What the stage says about one sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Bridged<T: Real> {
    /// Corrected angular rate, rad/s, sensor frame: feed this to the filter.
    pub gyr: Vector3<T>,
    /// Gyroscope axes clipped in this sample.
    pub gyro_clipped: [bool; 3],
    /// Accelerometer axes clipped in this sample.
    pub acc_clipped: [bool; 3],
    /// Do not correct the orientation with this accelerometer sample (clipped, or within
    /// the hold time after a clipped one, or unusable; impacts too with
    /// [`super::RecoveryParams::impacts_untrusted`]).
    pub acc_untrusted: bool,
    /// `|a|` above the impact threshold or a clipped accelerometer.
    pub impact: bool,
    /// Orientation uncertainty, rad (see `saturation::recovery`).
    pub uncertainty: T,
    /// `uncertainty` above the recovery threshold: converge fast at the next quasi-static
    /// samples.
    pub recovering: bool,
    /// The sample is quasi-static (slow, `|a| ≈ g`, accelerometer trusted).
    pub quasi_static: bool,
    /// A clipped axis of this sample was estimated from the centripetal acceleration.
    pub centripetal: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Coef<T: Real> {
    gyro: RailCoef<T>,
    acc: RailCoef<T>,
    bridge: BridgeCoef<T>,
    rec: RecoveryCoef<T>,
    lambda: T,
    lever_min_rate2: T,
}

impl<T: Real> Coef<T> {
    fn new(p: &SaturationParams<T>, dt: T) -> Self {
        let b = &p.bridge;
        let fit = (b.fit_t / dt).round();
        let fit = if fit.finite() { fit.to_f64().clamp(FIT_MIN as f64, FIT_MAX as f64) as usize } else { FIT_MIN };
        let first = b.first_clip_t / dt;
        let first_len = if first.finite() && first > T::zero() { first } else { T::zero() };
        let max_rate = if b.max_rate.finite() { b.max_rate.max(T::zero()) } else { T::zero() };
        let lambda =
            if b.lever_tau.finite() && b.lever_tau > T::zero() { (-dt / b.lever_tau).exp() } else { T::zero() };
        Self {
            gyro: RailCoef::new(&p.gyro),
            acc: RailCoef::new(&p.acc),
            bridge: BridgeCoef { fit, first_len, max_rate, dt },
            rec: RecoveryCoef::new(&p.recovery, dt),
            lambda,
            // `|ω| ≥ lever_min_rate` as `|ω|² ≥ lever_min_rate²` (no square root per sample).
            lever_min_rate2: {
                let r = b.lever_min_rate;
                if r > T::zero() {
                    r * r
                } else if r <= T::zero() {
                    T::zero()
                } else {
                    r // NaN: no rate qualifies, as before
                }
            },
        }
    }
}

/// The saturation stage (issue 11): finds clipped gyroscope and accelerometer axes
/// (`saturation::detect`), bridges clipped gyroscope axes (`saturation::bridge`,
/// `saturation::centripetal`) and says how far the orientation can be trusted
/// (`saturation::recovery`). Gyro in → corrected gyro out, in front of any filter; fixed-size
/// state, no allocation, no panic on any input.
///
/// ```
/// use drift_core::advanced::{Saturation, SaturationParams};
/// use drift_core::Sample;
/// let mut stage = Saturation::<f32>::new(SaturationParams::default());
/// let out = stage.update(&Sample::imu([0.1, 0.0, 0.0], [0.0, 0.0, 9.81]), 0.01);
/// assert_eq!(out.gyr.x, 0.1);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Saturation<T: Real> {
    params: SaturationParams<T>,
    coef: Option<(T, Coef<T>)>,
    state: SaturationState<T>,
}

/// The up direction in the sensor frame of an orientation `q` (sensor → ENU): what
/// [`Saturation::update_with_up`] takes from the filter.
#[inline]
pub fn up_in_sensor<T: Real>(q: &UnitQuaternion<T>) -> Vector3<T> {
    q.inverse_transform_vector(&Vector3::z())
}

fn finite_nonneg<T: Real>(x: T) -> T {
    if x.finite() && x > T::zero() {
        x
    } else {
        T::zero()
    }
}

impl<T: Real> Saturation<T> {
    /// A stage with `params`.
    pub fn new(params: SaturationParams<T>) -> Self {
        Self { params, coef: None, state: SaturationState::default() }
    }

    /// Rebuilds the state from the parameters.
    pub fn reset(&mut self) {
        *self = Self::new(self.params);
    }

    /// The parameters in use.
    pub fn params(&self) -> SaturationParams<T> {
        self.params
    }

    /// A copy of the state.
    pub fn state(&self) -> SaturationState<T> {
        self.state
    }

    /// Replaces the state (resume a saved run). Any value is safe.
    pub fn set_state(&mut self, state: SaturationState<T>) {
        self.state = state;
    }

    /// Counters since the last reset.
    pub fn diagnostics(&self) -> SaturationDiagnostics {
        self.state.diag
    }

    /// One sample without an orientation: detection, extrapolation and recovery (no
    /// centripetal estimate).
    #[inline]
    pub fn update(&mut self, s: &Sample<T>, dt: T) -> Bridged<T> {
        self.update_with_up(s, dt, None)
    }

    /// One sample, `dt` seconds after the previous one; `up` is the up direction in the
    /// sensor frame from the filter's current orientation ([`up_in_sensor`]), which the
    /// centripetal estimate needs (gravity is subtracted from the accelerometer).
    pub fn update_with_up(&mut self, s: &Sample<T>, dt: T, up: Option<&Vector3<T>>) -> Bridged<T> {
        step(&self.params, &mut self.coef, &mut self.state, s, dt, || up.copied())
    }
}

/// The coefficients of the stage for one `dt`, cached by a filter that keeps the stage's
/// state inside its own (`None`: not derived yet).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct StageCoef<T: Real>(Option<(T, Coef<T>)>);

impl<T: Real> StageCoef<T> {
    /// One sample of the stage with the parameters `p`, the state `st` and these
    /// coefficients (rebuilt when `dt` changes): [`Saturation::update_with_up`] for a filter
    /// that owns the state. `up` is asked for only when the centripetal estimate needs it
    /// (learning the lever or bridging a clipped axis), at most once.
    #[inline]
    pub(crate) fn step(
        &mut self,
        p: &SaturationParams<T>,
        st: &mut SaturationState<T>,
        s: &Sample<T>,
        dt: T,
        up: impl FnOnce() -> Option<Vector3<T>>,
    ) -> Bridged<T> {
        if let Some((d, c)) = &self.0 {
            if *d == dt {
                if let Some(out) = quiet(p, c, st, s, dt) {
                    return out;
                }
            }
        }
        step(p, &mut self.0, st, s, dt, up)
    }
}

/// [`step`] of the common sample, inlined into the filter: every axis of both sensors
/// quiet (far below any rail: [`RailCoef::is_quiet`]), no clipped interval open, nothing
/// for the lever to learn (slower than `lever_min_rate`, or no previous rate). Bit for bit
/// what `step` does with it (tested); `None` for any other sample. `dt` is the step the
/// coefficients `c` were derived for (so usable).
#[inline(always)]
fn quiet<T: Real>(
    p: &SaturationParams<T>,
    c: &Coef<T>,
    st: &mut SaturationState<T>,
    s: &Sample<T>,
    dt: T,
) -> Option<Bridged<T>> {
    let g = s.gyr;
    let ok = c.gyro.is_quiet(&g)
        && c.acc.is_quiet(&s.acc)
        && usable3(&s.acc)
        && (st.prev_gyr.is_none() || g.norm_squared() < c.lever_min_rate2)
        && st.axes.iter().all(|a| matches!(a.phase, Phase::Idle));
    if !ok {
        return None;
    }
    quiet_step(&mut st.acc_rails, &s.acc, &mut st.diag.acc);
    quiet_step(&mut st.gyro_rails, &g, &mut st.diag.gyro);
    for (a, &x) in st.axes.iter_mut().zip(g.iter()) {
        a.push(x);
    }
    st.prev_gyr = Some(g);
    st.frame = UnitQuaternion::identity();
    // `g + 0` as `step` forms it (a −0 rate comes out +0).
    let mut out = Bridged { gyr: g + Vector3::zeros(), ..Bridged::default() };
    let n = s.acc.norm();
    let r = &st.recovery;
    let calm = r.sigma == T::zero() && !r.sigma.is_sign_negative() && r.hold == T::zero() && !r.impact;
    if calm && n <= p.recovery.impact_acc {
        // No uncertainty, no hold, no impact (nor one now): the recovery signal stays at
        // rest, and only the quasi-static test is left of its step.
        out.quasi_static = slow_and_level(&p.recovery, &c.rec, out.gyr.norm_squared(), n);
        out.recovering = T::zero() > p.recovery.threshold;
        return Some(out);
    }
    Some(finish(p, c, st, out, &g, Some(n), false, false, dt))
}

fn step<T: Real>(
    params: &SaturationParams<T>,
    coef: &mut Option<(T, Coef<T>)>,
    st: &mut SaturationState<T>,
    s: &Sample<T>,
    dt: T,
    up: impl FnOnce() -> Option<Vector3<T>>,
) -> Bridged<T> {
    let mut out = Bridged {
        gyr: s.gyr,
        uncertainty: finite_nonneg(st.recovery.sigma),
        acc_untrusted: true,
        ..Bridged::default()
    };
    if !dt_ok(dt) || !finite3(&s.gyr) {
        st.diag.skipped = st.diag.skipped.saturating_add(1);
        return out;
    }
    // By reference: the parameters and coefficients are a few hundred bytes.
    let c = match coef {
        Some((d, c)) if *d == dt => &*c,
        _ => &coef.insert((dt, Coef::new(params, dt))).1,
    };
    let p = params;

    // Accelerometer: clipping and norm.
    let acc_ok = usable3(&s.acc);
    let acc_clip = if acc_ok {
        sensor_step(&c.acc, &mut st.acc_rails, &s.acc, &mut st.diag.acc)
    } else {
        [AxisClip::default(); 3]
    };
    out.acc_clipped = acc_clip.map(|a| a.clipped);
    let acc_any = out.acc_clipped.iter().any(|&b| b);

    // Gyroscope: clipping, then open / continue / close the intervals.
    let g = s.gyr;
    let clip = sensor_step(&c.gyro, &mut st.gyro_rails, &g, &mut st.diag.gyro);
    out.gyro_clipped = clip.map(|a| a.clipped);
    let any = out.gyro_clipped.iter().any(|&b| b);
    let frame = st.frame;
    let mut excess = Vector3::zeros();
    let mut sign = [T::zero(); 3];
    if !any && st.axes.iter().all(|a| matches!(a.phase, Phase::Idle)) {
        // Nothing clipped and no interval open (almost every sample): each axis only
        // remembers the sample (all `AxisBridge::begin` does then).
        for (a, &x) in st.axes.iter_mut().zip(g.iter()) {
            a.push(x);
        }
    } else {
        for i in 0..3 {
            let side = clip[i].clipped.then(|| (if clip[i].sign >= 0 { T::one() } else { -T::one() }, clip[i].late));
            let o = st.axes[i].begin(g[i], side, &frame, &Vector3::ith(i, T::one()), &c.bridge);
            if o.closed {
                // Only a closing interval catches up (zero otherwise).
                if o.catch_up != Vector3::zeros() {
                    st.diag.catch_ups = st.diag.catch_ups.saturating_add(1);
                }
                excess += o.catch_up / dt;
            }
            if let Some((sg, _)) = side {
                sign[i] = sg;
            }
        }
    }

    // The accelerometer without gravity (for the lever and the centripetal estimate only).
    let gravity_free = |u: Option<Vector3<T>>| match u {
        Some(u) if acc_ok && !acc_any && finite3(&u) => {
            let y = s.acc - u * p.bridge.gravity;
            finite3(&y).then_some(y)
        }
        _ => None,
    };

    if any {
        // The stage frame in the middle of this sample, for the bridged axes (only they use
        // it: derived here, not per sample).
        let mid = integrate_exact(&frame, &g, dt * T::lit(0.5)).unwrap_or(frame);
        // Extrapolated excess, then the centripetal estimate when the lever is known.
        let mut w0 = g;
        let mut dir = Vector3::zeros();
        for i in 0..3 {
            if sign[i] != T::zero() {
                let e = st.axes[i].extrapolate(&c.bridge);
                w0[i] = g[i] + sign[i] * e;
                dir[i] = sign[i] * (e + T::lit(0.1) * g[i].abs());
            }
        }
        let lever =
            if p.bridge.centripetal { st.lever.lever(p.bridge.min_explained, p.bridge.min_lever) } else { None };
        let cen = lever.and_then(|l| {
            let y = gravity_free(up())?;
            solve(&l, &y, &g, &dir, c.bridge.max_rate)
                .filter(|w| (0..3).all(|i| sign[i] == T::zero() || sign[i] * w[i] >= g[i].abs()))
        });
        out.centripetal = cen.is_some();
        for i in 0..3 {
            if sign[i] != T::zero() {
                let e = match cen {
                    Some(w) => sign[i] * (w[i] - g[i]),
                    None => sign[i] * (w0[i] - g[i]),
                };
                let axis_g = mid * Vector3::ith(i, T::one());
                excess[i] += st.axes[i].commit(g[i], e, &axis_g, cen.is_some(), &c.bridge);
            }
        }
        st.diag.bridged = st.diag.bridged.saturating_add(1);
        if cen.is_some() {
            st.diag.centripetal = st.diag.centripetal.saturating_add(1);
        }
        st.prev_gyr = None;
    } else {
        if let Some(pg) = st.prev_gyr {
            if g.norm_squared() >= c.lever_min_rate2 {
                if let Some(y) = gravity_free(up()) {
                    // Rate derivative from the previous unclipped sample.
                    let wd = Some((g - pg) / dt).filter(finite3).unwrap_or_else(Vector3::zeros);
                    st.lever.learn(&g, &wd, &y, c.lambda);
                }
            }
        }
        st.prev_gyr = Some(g);
    }

    let gyr = g + excess;
    out.gyr = if finite3(&gyr) { gyr } else { g };
    st.frame = if st.axes.iter().all(|a| matches!(a.phase, Phase::Idle)) {
        UnitQuaternion::identity()
    } else {
        integrate_exact(&frame, &out.gyr, dt).unwrap_or(UnitQuaternion::identity())
    };
    finish(p, c, st, out, &g, acc_ok.then(|| s.acc.norm()), acc_any, any, dt)
}

/// The recovery signal and the counters of one sample whose rate `out.gyr` is set (the
/// measured rate `g`; `acc_norm` `None` for an unusable accelerometer).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn finish<T: Real>(
    p: &SaturationParams<T>,
    c: &Coef<T>,
    st: &mut SaturationState<T>,
    mut out: Bridged<T>,
    g: &Vector3<T>,
    acc_norm: Option<T>,
    acc_any: bool,
    any: bool,
    dt: T,
) -> Bridged<T> {
    let bridged = (out.gyr - g).abs().sum() * dt;
    let r = st.recovery.step(
        &p.recovery,
        &c.rec,
        &RecoveryIn { acc_norm, acc_clipped: acc_any, rate2: out.gyr.norm_squared(), bridged, gyro_clipped: any },
        dt,
    );
    if r.impact_onset {
        st.diag.impacts = st.diag.impacts.saturating_add(1);
    }
    if r.acc_untrusted {
        st.diag.acc_untrusted = st.diag.acc_untrusted.saturating_add(1);
    }
    out.acc_untrusted = r.acc_untrusted;
    out.impact = r.impact;
    out.uncertainty = r.sigma;
    out.recovering = r.recovering;
    out.quasi_static = r.quasi_static;
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quiet_path_is_bit_for_bit_the_full_step() {
        // Quiet motion with clipped bursts (gyroscope at ±6 rad/s, accelerometer at ±39 m/s²),
        // a rest, a −0 rate: every sample through the filter's entry (quiet path first) and
        // through the full step, outputs and states compared exactly.
        let p = SaturationParams::<f64>::default();
        let dt = 0.005;
        let (mut coef_a, mut st_a) = (StageCoef::default(), SaturationState::default());
        let (mut coef_b, mut st_b) = (None, SaturationState::default());
        let mut quiet_taken = 0;
        for k in 0..6000 {
            let t = k as f64 * dt;
            let burst = (t % 10.0) > 6.0 && (t % 10.0) < 7.5;
            let amp = if burst { 9.0 } else { 0.6 };
            let clip = |x: f64, r: f64| x.clamp(-r, r);
            let gyr = Vector3::new(
                clip(amp * (7.0 * t).sin(), 6.0),
                0.5 * (0.8 * t).cos(),
                if t > 25.0 && t < 27.0 { -0.0 } else { 0.1 },
            );
            let acc = Vector3::new(clip(if burst { 45.0 * (7.0 * t).cos() } else { 0.3 }, 39.0), 0.2, 9.81);
            let s = Sample { gyr, acc, mag: None };
            let up = || Some(Vector3::z());
            if let Some((d, c)) = &coef_a.0 {
                let mut probe = st_a;
                if *d == dt && quiet(&p, c, &mut probe, &s, dt).is_some() {
                    quiet_taken += 1;
                }
            }
            let a = coef_a.step(&p, &mut st_a, &s, dt, up);
            let b = step(&p, &mut coef_b, &mut st_b, &s, dt, up);
            assert_eq!(a, b, "output at sample {k}");
            assert_eq!(st_a, st_b, "state at sample {k}");
            assert_eq!(a.gyr.z.to_bits(), b.gyr.z.to_bits(), "the sign of zero at sample {k}");
        }
        assert!(st_a.diag.gyro.intervals >= 3 && st_a.diag.acc.intervals >= 3, "{:?}", st_a.diag);
        assert!(quiet_taken > 4000, "the quiet path ran on {quiet_taken} of 6000 samples");
    }
}
