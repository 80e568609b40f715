//! Online bridging of one clipped gyroscope axis: extrapolate the trend while clipped, then
//! catch up on the whole interval once its end is seen.
//!
//! While the axis is clipped the rate is the rail plus the excess of a symmetric bump
//! ([`super::shape::parabola`]) that leaves the rail with the slope fitted before the clip
//! (sign kept, magnitude never below the rail) and lasts as long as the mean clipped
//! interval seen on this axis so far ([`BridgeParams::first_clip_t`] before the first one),
//! or the centripetal estimate when the stage has one.
//!
//! When the axis has been unclipped for the fit window after the interval, the exit
//! crossing and slope are fitted too and the excess of the interval is recomputed with the
//! two-sided Hermite bump ([`super::shape::hermite`]). The difference `δ_i` between it and
//! what was delivered at each clipped sample `i` is a rotation about the sensor axis *at
//! that sample*; by now the sensor has turned on, so the catch-up is each `δ_i` carried
//! into the current sensor frame: `c = Σ_i G_now⁻¹ G_i e_axis δ_i dt`, with `G` the stage's
//! integrated orientation (first-order composition of small rotations, the standard
//! propagation of an attitude error through the strapdown update, e.g. D. H. Titterton,
//! J. L. Weston, Strapdown Inertial Navigation Technology, 2nd ed., IET, 2004). Since the
//! Hermite excess is a cubic in `i` once the exit is known, the interval only accumulates
//! `Σ σ_i^p G_i e_axis` for `p = 0..3` (`σ = i / 16`) and the delivered
//! `Σ G_i e_axis d_i dt`: fixed state, exact combination at the end. The catch-up is added
//! to the rate of one sample, a fit window after the interval. Without the carrying, the
//! catch-up of a fast multi-axis motion lands on the wrong axis (at 20 rad/s the sensor
//! turns 0.4 rad during the 20 ms fit window).
//!
//! [`BridgeParams::first_clip_t`]: super::BridgeParams::first_clip_t

use super::shape::{entry_edge, exit_edge, hermite, hermite_poly, parabola, Edge};
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Unclipped samples kept per axis (the fit windows use at most [`FIT_MAX`]; the rest
/// absorbs a late-confirmed plateau).
pub const RING: usize = 40;
/// Largest fit window, samples.
pub const FIT_MAX: usize = 8;
/// Smallest fit window, samples.
pub const FIT_MIN: usize = 3;
/// Weight of the newest interval in the mean interval duration.
const DURATION_WEIGHT: f64 = 0.3;
/// Time scale of the polynomial moments, samples (keeps them near 1 in `f32`).
const MOMENT_SCALE: f64 = 16.0;

/// One clipped interval in progress.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Clip<T: Real> {
    /// `+1` or `−1`.
    pub sign: T,
    /// Sum of the clipped magnitudes (their mean is the rail level).
    pub rail_sum: T,
    /// Clipped samples so far.
    pub m: u16,
    /// Entry crossing.
    pub entry: Edge<T>,
    /// Excess angle delivered so far, rad.
    pub delivered: T,
    /// `Σ G_i e d_i dt`: the delivered excess in the stage frame, rad.
    pub delivered_g: Vector3<T>,
    /// `Σ σ_i^p G_i e`, `p = 0..3`: moments of the axis in the stage frame.
    pub moments: [Vector3<T>; 4],
    /// Largest excess the interval may have, rad/s.
    pub cap: T,
    /// Samples of the interval estimated from the centripetal acceleration.
    pub centripetal: u16,
    /// Unclipped samples seen since the interval ended.
    pub post: u8,
}

impl<T: Real> Clip<T> {
    fn rail(&self) -> T {
        if self.m > 0 {
            self.rail_sum / T::lit(f64::from(self.m))
        } else {
            T::zero()
        }
    }

    /// Adds sample `tau` of the interval with the axis `axis_g` in the stage frame.
    fn accumulate(&mut self, tau: T, axis_g: &Vector3<T>) {
        let s = tau / T::lit(MOMENT_SCALE);
        let mut w = T::one();
        for m in &mut self.moments {
            *m += axis_g * w;
            w *= s;
        }
    }
}

/// Phase of an axis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Phase<T: Real> {
    /// Not clipped, no interval pending.
    #[default]
    Idle,
    /// Inside a clipped interval.
    Clipped(Clip<T>),
    /// After an interval, collecting the exit window.
    Post(Clip<T>),
}

/// State of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisBridge<T: Real> {
    /// Last unclipped samples (raw, signed), ring.
    pub ring: [T; RING],
    /// Next write position of `ring`.
    pub head: u8,
    /// Unclipped samples in `ring` contiguous with now (at most [`RING`]).
    pub len: u8,
    /// Phase.
    pub phase: Phase<T>,
    /// Mean clipped-interval duration seen on this axis, s (0 before the first).
    pub clip_t: T,
}

impl<T: Real> Default for AxisBridge<T> {
    fn default() -> Self {
        Self { ring: [T::zero(); RING], head: 0, len: 0, phase: Phase::Idle, clip_t: T::zero() }
    }
}

/// What the first half of a step did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisOut<T: Real> {
    /// Catch-up rotation to add in this sample, rad, current sensor frame.
    pub catch_up: Vector3<T>,
    /// The sample is clipped.
    pub clipped: bool,
    /// A clipped interval was closed by this sample.
    pub closed: bool,
}

/// Coefficients of the axis bridge for one `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BridgeCoef<T: Real> {
    /// Fit window, samples.
    pub fit: usize,
    /// Assumed duration of the first interval, samples.
    pub first_len: T,
    /// Largest rate, rad/s.
    pub max_rate: T,
    /// dt, s.
    pub dt: T,
}

impl<T: Real> AxisBridge<T> {
    /// The last `k` contiguous unclipped samples as magnitudes on side `sign`, oldest
    /// first, into `buf`; returns how many.
    fn window(&self, k: usize, sign: T, buf: &mut [T; FIT_MAX]) -> usize {
        let n = k.min(usize::from(self.len)).min(FIT_MAX).min(RING);
        let head = usize::from(self.head) % RING;
        for (j, b) in buf.iter_mut().take(n).enumerate() {
            // j = 0 is the oldest of the n newest samples.
            let idx = (head + RING * 2 - n + j) % RING;
            *b = sign * self.ring[idx];
        }
        n
    }

    #[inline(always)]
    pub(super) fn push(&mut self, x: T) {
        // Every sample of every axis: no division (a state from `set_state` may hold any
        // `head`; it is taken modulo RING only then).
        let head = usize::from(self.head);
        let head = if head < RING { head } else { head % RING };
        self.ring[head] = x;
        self.head = if head + 1 < RING { head as u8 + 1 } else { 0 };
        self.len = if usize::from(self.len) < RING { self.len + 1 } else { RING as u8 };
    }

    /// Drops the newest `n` samples (a plateau confirmed late).
    fn drop_newest(&mut self, n: u16) {
        let n = usize::from(n).min(usize::from(self.len)).min(RING);
        let head = usize::from(self.head) % RING;
        self.head = ((head + RING - n) % RING) as u8;
        self.len = (usize::from(self.len).min(RING) - n) as u8;
    }

    fn assumed_len(&self, c: &BridgeCoef<T>) -> T {
        if self.clip_t.finite() && self.clip_t > T::zero() {
            self.clip_t / c.dt
        } else {
            c.first_len
        }
    }

    /// The excess the online bump gives the current sample of an interval (rad/s, ≥ 0).
    pub fn extrapolate(&self, c: &BridgeCoef<T>) -> T {
        match self.phase {
            Phase::Clipped(clip) => {
                let e = parabola(&clip.entry, self.assumed_len(c), T::lit(f64::from(clip.m)));
                e.min(clip.cap)
            }
            _ => T::zero(),
        }
    }

    /// Starts an interval at raw value `x` (clipped) on side `sign`, `late` samples before
    /// this one already clipped; `axis_g` is the axis in the stage frame now.
    fn open(&mut self, x: T, sign: T, late: u16, axis_g: &Vector3<T>, c: &BridgeCoef<T>) {
        self.drop_newest(late);
        let mut buf = [T::zero(); FIT_MAX];
        let n = self.window(c.fit, sign, &mut buf);
        let rail = sign * x;
        // The late samples are the first ones of the interval: index 0 is the oldest.
        let entry = entry_edge(&buf[..n], rail);
        let late = late.min(u16::MAX - 1);
        let mut clip = Clip {
            sign,
            rail_sum: rail * T::lit(f64::from(late)),
            m: late,
            entry,
            cap: (c.max_rate - rail).max(T::zero()),
            ..Clip::default()
        };
        for i in 0..late {
            clip.accumulate(T::lit(f64::from(i)), axis_g);
        }
        self.phase = Phase::Clipped(clip);
        self.len = 0;
    }

    /// Closes the pending interval with the exit window collected so far; `frame` is the
    /// stage's orientation now. Returns the catch-up rotation in the current sensor frame.
    fn close(&mut self, frame: &UnitQuaternion<T>, c: &BridgeCoef<T>) -> Vector3<T> {
        let (Phase::Post(clip) | Phase::Clipped(clip)) = self.phase else {
            return Vector3::zeros();
        };
        self.phase = Phase::Idle;
        let mut buf = [T::zero(); FIT_MAX];
        let n = self.window(usize::from(clip.post), clip.sign, &mut buf);
        let m = T::lit(f64::from(clip.m));
        let rail = clip.rail();
        let exit = if n >= 2 { exit_edge(&buf[..n], m, rail) } else { Edge { t: m - T::lit(0.5), s: clip.entry.s } };
        let dur = (exit.t - clip.entry.t) * c.dt;
        if dur.finite() && dur > T::zero() {
            let w = T::lit(DURATION_WEIGHT);
            self.clip_t = if self.clip_t.finite() && self.clip_t > T::zero() {
                self.clip_t + w * (dur - self.clip_t)
            } else {
                dur
            };
        }
        if clip.m == 0 || u32::from(clip.centripetal) * 2 >= u32::from(clip.m) {
            return Vector3::zeros();
        }
        // The bump is scaled down as a whole if its peak would exceed the rate cap.
        let mut peak = T::zero();
        for i in 0..clip.m {
            peak = peak.max(hermite(&clip.entry, &exit, T::lit(f64::from(i))));
        }
        let k = if peak > clip.cap && peak > T::zero() { clip.cap / peak } else { T::one() };
        let coef = hermite_poly(&clip.entry, &exit, T::lit(MOMENT_SCALE));
        let mut want = Vector3::zeros();
        for (cp, mp) in coef.iter().zip(&clip.moments) {
            want += mp * *cp;
        }
        let v = (want * (k * clip.sign * c.dt)) - clip.delivered_g;
        let v = frame.inverse_transform_vector(&v);
        if v.iter().all(|x| x.finite()) {
            v
        } else {
            Vector3::zeros()
        }
    }

    /// First half of a step with the finite raw sample `x` and its detection result
    /// (`Some((sign, late))` when clipped: side ±1 and the earlier samples newly known
    /// clipped); `frame` is the stage's orientation before this sample and `axis` this
    /// axis's unit vector. Opens, continues or closes intervals; for an unclipped sample
    /// this is the whole step. For a clipped one, call [`Self::extrapolate`] and then
    /// [`Self::commit`].
    pub fn begin(
        &mut self,
        x: T,
        clipped: Option<(T, u16)>,
        frame: &UnitQuaternion<T>,
        axis: &Vector3<T>,
        c: &BridgeCoef<T>,
    ) -> AxisOut<T> {
        let mut out = AxisOut::default();
        match clipped {
            Some((sign, late)) => {
                out.clipped = true;
                let restart = match self.phase {
                    Phase::Clipped(clip) => clip.sign != sign,
                    _ => true,
                };
                if restart {
                    if let Phase::Post(ref mut prev) = self.phase {
                        // Late plateau samples are not part of the previous exit window.
                        prev.post = prev.post.saturating_sub(late.min(255) as u8);
                    }
                    out.closed = !matches!(self.phase, Phase::Idle);
                    out.catch_up = self.close(frame, c);
                    self.open(x, sign, late, &(frame * axis), c);
                }
            }
            None => {
                self.push(x);
                match self.phase {
                    Phase::Clipped(clip) => self.phase = Phase::Post(Clip { post: 1, ..clip }),
                    Phase::Post(ref mut clip) => clip.post = clip.post.saturating_add(1),
                    Phase::Idle => {}
                }
                if let Phase::Post(clip) = self.phase {
                    if usize::from(clip.post) >= c.fit {
                        out.catch_up = self.close(frame, c);
                        out.closed = true;
                    }
                }
            }
        }
        out
    }

    /// Second half of a step for a clipped sample: the magnitude `excess` (rad/s, ≥ 0)
    /// the stage chose is delivered; `axis_g` is this axis in the stage frame at this
    /// sample, `centripetal` says where the excess came from. Returns the signed excess.
    pub fn commit(&mut self, x: T, excess: T, axis_g: &Vector3<T>, centripetal: bool, c: &BridgeCoef<T>) -> T {
        let Phase::Clipped(ref mut clip) = self.phase else {
            return T::zero();
        };
        let e = if excess.finite() { excess.max(T::zero()).min(clip.cap) } else { T::zero() };
        clip.accumulate(T::lit(f64::from(clip.m)), axis_g);
        clip.delivered += e * c.dt;
        clip.delivered_g += axis_g * (clip.sign * e * c.dt);
        clip.rail_sum += clip.sign * x;
        clip.m = clip.m.saturating_add(1);
        if centripetal {
            clip.centripetal = clip.centripetal.saturating_add(1);
        }
        clip.sign * e
    }
}
