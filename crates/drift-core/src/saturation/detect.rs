//! Clipping detection per axis and sign: a known full scale, or a rail learned from the
//! data as a flat plateau at the running maximum that the signal entered steeply.
//!
//! # Learned rail
//! Per axis and sign, with `v = ±x > 0` and the running maximum `M` of `v`:
//! 1. a **run** is a maximal sequence of consecutive samples whose span
//!    `max − min ≤ B = 2 · wobble · M` (the wobble of a calibrated value at the rail);
//! 2. its **entry step** `e` is the rise from the sample before the run to its first one (a
//!    run restarts at the previous sample when that one lies within the band of the new
//!    level: a sample that happens to land just below the rail joins the plateau);
//! 3. the run **confirms a rail** when it is at the running maximum (`max ≥ M − B`), at
//!    least `min_rail` high, entered rising (`e > 0`), at least `min_plateau` samples long
//!    and `e · length ≥ steepness · B`.
//!
//! Step 3's last test separates a rail from a smooth peak. A signal with bounded curvature
//! `c` whose top lies within a band of width `B` stays there for `T = 2 √(2B / c)` and enters
//! it with slope `s = c T / 2`, so `s · T = 4 B` whatever `c`: the top of a parabola. A
//! clipped signal enters the rail with the slope of the true motion and stays as long as the
//! motion exceeds the rail, so `s · T` is many times `4 B`. With `steepness = 16` no rail is
//! confirmed on any of the 12 unclipped BROAD trials (docs/sport.md), while every software
//! clip at 300–800 °/s is found.
//!
//! Once confirmed, a sample with `v ≥ R − wobble · R` is clipped at once. A sample above
//! `R + 2 · wobble · R` proves the rail wrong: it is forgotten (counted as revoked) and
//! learning restarts. The samples of the confirming run before the confirming one were
//! clipped too; [`AxisClip::late`] says how many, so the bridge can catch up on them.
//!
//! A constant rate held at the take's maximum after a steep rise (a turntable) is
//! indistinguishable from a rail by the data alone: give the full scale for such takes.

use super::params::RailParams;
use crate::Real;
use nalgebra::Vector3;

/// Learning state of one axis and sign.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ChannelState<T: Real> {
    /// Running maximum of `±x`, SI units.
    pub max: T,
    /// Confirmed rail (magnitude), SI units.
    pub rail: Option<T>,
    /// Length of the current run, samples.
    pub run: u16,
    /// Smallest value of the current run.
    pub lo: T,
    /// Largest value of the current run.
    pub hi: T,
    /// Entry step of the current run.
    pub entry: T,
}

/// Detection state of one axis: the positive and negative channel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisState<T: Real> {
    /// `+x` side.
    pub pos: ChannelState<T>,
    /// `−x` side.
    pub neg: ChannelState<T>,
}

/// Detection state of one three-axis sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RailState<T: Real> {
    /// Per axis.
    pub axes: [AxisState<T>; 3],
    /// The last two samples, newest first (stored as given, read with a non-finite value
    /// as 0; every axis of a sample is taken together).
    pub prev: [Vector3<T>; 2],
    /// How many of `prev` are real samples (a run needs its history to have an entry).
    pub seen: u8,
}

/// What detection says about one sample of one axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AxisClip {
    /// The sample is clipped.
    pub clipped: bool,
    /// `+1` at the positive rail, `−1` at the negative one, 0 when not clipped.
    pub sign: i8,
    /// Samples immediately before this one that turned out clipped now (a rail confirmed
    /// by this sample); 0 otherwise.
    pub late: u16,
    /// A rail was confirmed by this sample.
    pub learned: bool,
    /// A rail was revoked by this sample.
    pub revoked: bool,
}

/// Counters of one sensor's clipping.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ClipCounts {
    /// Samples with at least one clipped axis.
    pub samples: u32,
    /// Clipped intervals (runs of samples with at least one clipped axis).
    pub intervals: u32,
    /// Longest interval, samples.
    pub longest: u32,
    /// Length of the current interval, samples (0 outside one).
    pub current: u32,
    /// Rails confirmed from plateaus (learned rails only).
    pub rails_learned: u32,
    /// Rails revoked because a sample exceeded them.
    pub rails_revoked: u32,
}

impl ClipCounts {
    /// Records one sample: `clipped` any axis, `late` earlier samples newly known clipped.
    pub(crate) fn record(&mut self, clipped: bool, late: u16, learned: u32, revoked: u32) {
        self.rails_learned = self.rails_learned.saturating_add(learned);
        self.rails_revoked = self.rails_revoked.saturating_add(revoked);
        if !clipped {
            self.current = 0;
            return;
        }
        let late = u32::from(late);
        if self.current == 0 {
            self.intervals = self.intervals.saturating_add(1);
        }
        // Late samples were counted as unclipped; they belong to this interval.
        let add = if self.current == 0 { late.saturating_add(1) } else { 1 };
        self.samples = self.samples.saturating_add(add);
        self.current = self.current.saturating_add(add);
        self.longest = self.longest.max(self.current);
    }
}

/// [`RailParams`] sanitised once (derived with the stage's coefficients, not per sample):
/// the hot path of detection is a handful of comparisons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RailCoef<T: Real> {
    /// `(1 − margin) · full_scale` when the full scale is known.
    threshold: Option<T>,
    /// `wobble`, finite and ≥ 0.
    wob: T,
    /// `steepness`, finite and ≥ 0.
    steep: T,
    /// `max(min_plateau, 2)`.
    min_run: u16,
    /// `min_rail`.
    min_rail: T,
    /// `(1 − 8 · wobble) · min_rail`: a smaller `|x|` cannot be part of a plateau that
    /// confirms a rail (see [`axis_step`]), so such a sample only ends the current runs.
    quiet: T,
}

impl<T: Real> RailCoef<T> {
    /// The coefficients of `p`.
    pub(crate) fn new(p: &RailParams<T>) -> Self {
        let threshold = p.known_full_scale().map(|fs| {
            let m = if p.full_scale_margin.finite() { p.full_scale_margin } else { T::zero() };
            fs * (T::one() - m)
        });
        let wob = if p.wobble.finite() { p.wobble.max(T::zero()) } else { T::zero() };
        let steep = if p.steepness.finite() { p.steepness.max(T::zero()) } else { T::zero() };
        let quiet = p.min_rail * (T::one() - T::lit(8.0) * wob);
        Self { threshold, wob, steep, min_run: p.min_plateau.max(2), min_rail: p.min_rail, quiet }
    }
}

/// One sample of one sign channel; `v > 0`, `h` the last three samples on the same sign
/// (newest first, may be ≤ 0).
#[inline(always)]
fn channel_step<T: Real>(p: &RailCoef<T>, c: &mut ChannelState<T>, v: T, h: [T; 2], seen: u8) -> AxisClip {
    let mut out = AxisClip::default();
    let wob = p.wob;
    if let Some(r) = c.rail {
        let band = wob * r;
        if !(r.finite() && v <= r + band + band) {
            c.rail = None;
            c.max = v;
            c.run = 0;
            out.revoked = true;
        } else if v >= r - band {
            out.clipped = true;
            return out;
        }
    }
    if !(c.max.finite() && c.max >= v) {
        c.max = v;
    }
    let band = T::lit(2.0) * wob * c.max;
    let (lo, hi) = (c.lo.min(v), c.hi.max(v));
    if c.run > 0 && hi - lo <= band {
        c.run = c.run.saturating_add(1);
        c.lo = lo;
        c.hi = hi;
    } else if c.run > 0 && (v - h[0]).abs() <= band {
        // The previous sample already lay near this level (the true signal crossed the
        // rail just before it was sampled): the run starts there.
        c.run = 2;
        c.lo = v.min(h[0]);
        c.hi = v.max(h[0]);
        c.entry = if seen >= 2 { h[0] - h[1] } else { T::zero() };
    } else {
        c.run = 1;
        c.lo = v;
        c.hi = v;
        c.entry = if seen >= 1 { v - h[0] } else { T::zero() };
    }
    // The cheap tests first: most samples end at the first one.
    let confirmed = c.run >= p.min_run
        && c.hi >= p.min_rail
        && c.hi >= c.max - band
        && c.entry > T::zero()
        && c.entry * T::lit(f64::from(c.run)) >= p.steep * band;
    if confirmed {
        c.rail = Some(T::lit(0.5) * (c.lo + c.hi));
        out.clipped = true;
        out.learned = true;
        out.late = c.run - 1;
        c.run = 0;
    }
    out
}

/// One finite sample `x` of one axis.
///
/// A quiet sample, `|x| < (1 − 8 · wob) · min_rail`, only ends both runs. No run holding it
/// could confirm a rail: a confirming run spans at most `B = 2 · wob · M` (`M` the running
/// maximum then) and reaches `M − B ≥ min_rail − B`, so all its samples are at least
/// `(1 − 4 · wob) · M`; ending the run early instead can only split off a suffix of it,
/// whose samples lie within a band or two of the quiet one, still below that level. Quiet
/// samples never lead the running maximum of a take that reaches a rail, and a confirmed
/// rail lies far above them. Most samples of most takes are quiet: detection then costs a
/// comparison per axis.
#[inline(always)]
fn axis_step<T: Real>(p: &RailCoef<T>, a: &mut AxisState<T>, x: T, h: [T; 2], seen: u8) -> AxisClip {
    if p.threshold.is_none() && x.abs() < p.quiet {
        a.pos.run = 0;
        a.neg.run = 0;
        return AxisClip::default();
    }
    if let Some(th) = p.threshold {
        let clipped = x.abs() >= th;
        let sign = if !clipped {
            0
        } else if x > T::zero() {
            1
        } else {
            -1
        };
        return AxisClip { clipped, sign, ..AxisClip::default() };
    }
    let mut out = if x > T::zero() {
        a.neg.run = 0;
        channel_step(p, &mut a.pos, x, h, seen)
    } else if x < T::zero() {
        a.pos.run = 0;
        channel_step(p, &mut a.neg, -x, h.map(|v| -v), seen)
    } else {
        a.pos.run = 0;
        a.neg.run = 0;
        AxisClip::default()
    };
    if out.clipped {
        out.sign = if x > T::zero() { 1 } else { -1 };
    }
    out
}

impl<T: Real> RailCoef<T> {
    /// A quiet sample on every axis (the common case, rails learned from the data): no run
    /// can hold it.
    #[inline(always)]
    pub(crate) fn is_quiet(&self, v: &Vector3<T>) -> bool {
        self.threshold.is_none() && v.iter().all(|x| x.abs() < self.quiet)
    }
}

/// [`sensor_step`] of a sample [`RailCoef::is_quiet`] passed: the history moves on, both
/// runs of every axis end, the counters record an unclipped sample.
#[inline(always)]
pub(crate) fn quiet_step<T: Real>(s: &mut RailState<T>, v: &Vector3<T>, counts: &mut ClipCounts) {
    s.prev = [*v, s.prev[0]];
    s.seen = (s.seen.min(2) + 1).min(2);
    for a in &mut s.axes {
        a.pos.run = 0;
        a.neg.run = 0;
    }
    counts.record(false, 0, 0, 0);
}

/// Detection over the three axes of a finite sample `v`; records the counters.
#[inline]
pub(crate) fn sensor_step<T: Real>(
    c: &RailCoef<T>,
    s: &mut RailState<T>,
    v: &Vector3<T>,
    counts: &mut ClipCounts,
) -> [AxisClip; 3] {
    if c.is_quiet(v) {
        quiet_step(s, v, counts);
        return [AxisClip::default(); 3];
    }
    let (h0, h1) = (s.prev[0], s.prev[1]);
    let seen = s.seen.min(2);
    s.prev = [*v, h0];
    s.seen = (seen + 1).min(2);
    let z = |v: T| if v.finite() { v } else { T::zero() };
    let h = |i: usize| [z(h0[i]), z(h1[i])];
    let out = [
        axis_step(c, &mut s.axes[0], v[0], h(0), seen),
        axis_step(c, &mut s.axes[1], v[1], h(1), seen),
        axis_step(c, &mut s.axes[2], v[2], h(2), seen),
    ];
    let any = out[0].clipped | out[1].clipped | out[2].clipped;
    let late = out[0].late.max(out[1].late).max(out[2].late);
    let flag = |b: bool| u32::from(b);
    let learned = flag(out[0].learned) + flag(out[1].learned) + flag(out[2].learned);
    let revoked = flag(out[0].revoked) + flag(out[1].revoked) + flag(out[2].revoked);
    counts.record(any, late, learned, revoked);
    out
}

impl<T: Real> RailState<T> {
    /// The rails confirmed so far, `[axis][0 = +, 1 = −]`, SI units.
    pub fn rails(&self) -> [[Option<T>; 2]; 3] {
        self.axes.map(|a| [a.pos.rail, a.neg.rail])
    }
}
