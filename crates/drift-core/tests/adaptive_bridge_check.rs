//! The bridge check (`AdaptiveParams::bridge_check`, issue 11, docs/sport.md) on constructed
//! cases without a magnetometer, where the heading the clip lost can come back from nothing
//! but the right integration: a swing about a tilted axis (inclination *and* heading), the
//! gyroscope clipped at a known rail, the true rotation known exactly.
//! - A half-sine swing is one bump over the rail: the bridged rate is close to the truth,
//!   gravity at the first quasi-static sample says so, the filter switches to it and the
//!   heading comes back with the inclination.
//! - A flat-topped swing (the rate held just above the rail): the bump overshoots, gravity
//!   says the measured rate was closer, and the filter keeps it.

use drift_core::nalgebra::{self, Unit, UnitQuaternion, Vector3};
use drift_core::{Adaptive, AdaptiveParams, Init, Real, Sample};

const DT: f64 = 0.005;
const G: f64 = 9.81;
const REST_BEFORE: f64 = 3.0;
const SWING: f64 = 0.5;
const REST_AFTER: f64 = 3.0;
const RAIL: f64 = 5.0;
/// The flat top's rate: 5.3 rad/s on each clipped axis, 6 % over the rail.
const FLAT_PEAK: f64 = 5.3 * core::f64::consts::SQRT_2;

/// The true rate (rad/s) at time `t` from the swing's start: a half sine of `peak`, or with
/// `flat` a 50 ms ramp to `peak` held until 50 ms before the end.
fn rate(t: f64, peak: f64, flat: bool) -> f64 {
    if !(0.0..SWING).contains(&t) {
        return 0.0;
    }
    if flat {
        let ramp = 0.05;
        peak * (t / ramp).min((SWING - t) / ramp).min(1.0)
    } else {
        peak * (core::f64::consts::PI * t / SWING).sin()
    }
}

/// Runs the filter over the swing about the axis (1, 0, 1)/√2 with the gyroscope clipped at
/// `RAIL`; returns the total orientation error (°) after each sample, and the filter.
fn run<T: Real>(p: AdaptiveParams<T>, peak: f64, flat: bool) -> (Vec<f64>, Adaptive<T>) {
    let axis = Unit::new_normalize(Vector3::new(1.0, 0.0, 1.0));
    let mut f = Adaptive::new(p, Init::Given(UnitQuaternion::identity()));
    let n = ((REST_BEFORE + SWING + REST_AFTER) / DT).round() as usize;
    let mut angle = 0.0;
    let mut err = Vec::with_capacity(n);
    for i in 0..n {
        let w = rate(i as f64 * DT - REST_BEFORE, peak, flat);
        angle += w * DT;
        let q = UnitQuaternion::from_axis_angle(&axis, angle);
        let acc = q.inverse_transform_vector(&Vector3::z()) * G;
        let g = axis.into_inner() * w;
        let l = |v: f64| T::lit(v.clamp(-RAIL, RAIL));
        let a = |v: f64| T::lit(v);
        f.update(&Sample::imu([l(g.x), l(g.y), l(g.z)], [a(acc.x), a(acc.y), a(acc.z)]), T::lit(DT));
        let [qw, qx, qy, qz] = f.wxyz().map(|v| v.to_f64());
        let est = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(qw, qx, qy, qz));
        err.push(est.angle_to(&q).to_degrees());
    }
    (err, f)
}

fn after_swing(t: f64) -> usize {
    ((REST_BEFORE + SWING + t) / DT).round() as usize
}

fn with_check<T: Real>(on: bool) -> AdaptiveParams<T> {
    AdaptiveParams { bridge_check: on, ..AdaptiveParams::default() }
}

#[test]
fn one_bump_over_the_rail_is_taken_bridged_and_the_heading_comes_back() {
    let (measured, f0) = run::<f64>(with_check(false), 12.0, false);
    let (checked, f) = run::<f64>(with_check(true), 12.0, false);
    let i = after_swing(1.0);
    let last = checked.len() - 1;
    eprintln!(
        "measured {:.2}° / {:.2}°, checked {:.2}° / {:.2}°",
        measured[i], measured[last], checked[i], checked[last]
    );
    assert!(f0.saturation_diagnostics().gyro.intervals >= 1);
    assert_eq!(f0.bridge_switches(), 0);
    assert_eq!(f.bridge_switches(), 1, "one stretch, one switch");
    // Without a magnetometer the measured rate's lost heading stays lost; the bridged one
    // brings it back with the inclination.
    assert!(measured[last] > 20.0, "measured only: {:.2}°", measured[last]);
    assert!(checked[i] < 0.25 * measured[i] && checked[last] < 0.25 * measured[last]);
    // f32 the same.
    let (checked32, f32_) = run::<f32>(with_check(true), 12.0, false);
    assert_eq!(f32_.bridge_switches(), 1);
    assert!((checked32[last] - checked[last]).abs() < 0.5, "f32 {:.2}° vs f64 {:.2}°", checked32[last], checked[last]);
}

#[test]
fn a_flat_topped_swing_keeps_the_measured_rate() {
    let (measured, _) = run::<f64>(with_check(false), FLAT_PEAK, true);
    let (checked, f) = run::<f64>(with_check(true), FLAT_PEAK, true);
    let bridged_p = AdaptiveParams { bridge_gyro: true, bridge_check: false, ..AdaptiveParams::default() };
    let (bridged, fb) = run::<f64>(bridged_p, FLAT_PEAK, true);
    let last = checked.len() - 1;
    eprintln!("measured {:.2}°, checked {:.2}°, bridged {:.2}°", measured[last], checked[last], bridged[last]);
    assert!(fb.saturation_diagnostics().bridged > 0);
    assert!(
        bridged[last] > 2.0 * measured[last],
        "the bump overshoots: {:.2}° vs {:.2}°",
        bridged[last],
        measured[last]
    );
    assert_eq!(f.bridge_switches(), 0);
    assert_eq!(checked, measured, "the check only watched");
}
