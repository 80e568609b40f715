//! The adaptive filter on synthetic motion with known truth: rest bias, heading, magnetic
//! disturbance rejection, resume, f32/f64 agreement, every lever combination, offline
//! passes, and arbitrary (NaN/inf/huge/zero) input.

use drift_core::advanced::{estimate_offline, OfflineScratch};
use drift_core::{Adaptive, AdaptiveParams, Dt, Init, Sample, SkipReason, Step};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use proptest::prelude::*;

const DT: f64 = 0.01;
const G: f64 = 9.81;
/// Earth field in ENU, uT: north and down (dip about 65°).
fn field() -> Vector3<f64> {
    Vector3::new(0.0, 20.0, -43.0)
}

/// Samples for a true orientation path `q(t)` with angular rate `w(t)` (sensor frame), a
/// constant gyroscope offset, and an optional extra field in the earth frame.
fn synth(
    n: usize,
    q: impl Fn(f64) -> UnitQuaternion<f64>,
    w: impl Fn(f64) -> Vector3<f64>,
    offset: Vector3<f64>,
    extra: impl Fn(f64) -> Vector3<f64>,
) -> (Vec<Sample<f64>>, Vec<UnitQuaternion<f64>>) {
    let mut s = Vec::with_capacity(n);
    let mut truth = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * DT;
        let qi = q(t);
        let acc = qi.inverse_transform_vector(&Vector3::new(0.0, 0.0, G));
        let mag = qi.inverse_transform_vector(&(field() + extra(t)));
        s.push(Sample { gyr: w(t) + offset, acc, mag: Some(mag) });
        truth.push(qi);
    }
    (s, truth)
}

/// Rest for `rest` s, then rotation about a tilted axis at `rate` rad/s, sensor frame.
fn rest_then_turn(
    n: usize,
    rest: f64,
    rate: f64,
    offset: Vector3<f64>,
) -> (Vec<Sample<f64>>, Vec<UnitQuaternion<f64>>) {
    let axis = Vector3::new(0.3, -0.2, 1.0).normalize();
    let q0 = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7);
    synth(
        n,
        move |t| q0 * UnitQuaternion::from_scaled_axis(axis * rate * (t - rest).max(0.0)),
        move |t| if t >= rest { axis * rate } else { Vector3::zeros() },
        offset,
        |_| Vector3::zeros(),
    )
}

fn run(p: AdaptiveParams<f64>, s: &[Sample<f64>]) -> (Adaptive<f64>, Vec<UnitQuaternion<f64>>) {
    let mut f = Adaptive::new(p, Init::Fqa);
    let out = s
        .iter()
        .map(|x| {
            f.update(x, DT);
            f.quaternion()
        })
        .collect();
    (f, out)
}

fn max_err_deg(a: &[UnitQuaternion<f64>], b: &[UnitQuaternion<f64>], from: usize) -> f64 {
    a.iter().zip(b).skip(from).map(|(x, y)| x.angle_to(y).to_degrees()).fold(0.0, f64::max)
}

#[test]
fn rest_phase_estimates_gyro_offset() {
    let offset = Vector3::new(0.01, -0.007, 0.004); // rad/s (0.57, 0.40, 0.23 dps)
    let (s, _) = rest_then_turn(2000, 20.0, 0.0, offset);
    let (f, _) = run(AdaptiveParams::default(), &s);
    assert!(f.at_rest());
    let e = (f.bias() - offset).norm().to_degrees();
    assert!(e < 0.01, "offset error {e} dps");
}

#[test]
fn rest_bias_keeps_heading_through_a_turn() {
    // With the rest offset the gyro integrates cleanly through 60 s of turning; without
    // it, the 0.5 dps offset rotates the estimate until the magnetometer catches up.
    let offset = Vector3::new(0.0, 0.0, 0.5f64.to_radians());
    let (s, truth) = rest_then_turn(8000, 15.0, 0.8, offset);
    let (_, on) = run(AdaptiveParams::default(), &s);
    let off = AdaptiveParams { rest_bias: false, ..AdaptiveParams::default() };
    let (_, no) = run(off, &s);
    let (e_on, e_off) = (max_err_deg(&on, &truth, 1600), max_err_deg(&no, &truth, 1600));
    assert!(e_on < 1.0, "with rest bias {e_on}");
    assert!(e_on < 0.5 * e_off, "with {e_on} vs without {e_off}");
}

#[test]
fn converges_from_a_wrong_start() {
    let (s, truth) = rest_then_turn(10000, 100.0, 0.0, Vector3::zeros());
    let wrong = UnitQuaternion::from_euler_angles(0.5, 0.3, 2.0);
    let mut f = Adaptive::new(AdaptiveParams::default(), Init::Given(wrong));
    for x in &s {
        f.update(x, DT);
    }
    let e = f.quaternion().angle_to(truth.last().unwrap()).to_degrees();
    assert!(e < 0.5, "{e}");
}

#[test]
fn magnetic_disturbance_is_rejected() {
    // Static sensor; from 30 s to 50 s a magnet adds 25 uT eastwards. Rejection keeps the
    // heading; without it the heading swings towards the disturbed field.
    let q0 = UnitQuaternion::from_euler_angles(0.1, 0.2, -0.4);
    let extra = |t: f64| if (30.0..50.0).contains(&t) { Vector3::new(25.0, 0.0, 0.0) } else { Vector3::zeros() };
    let (s, truth) = synth(5000, move |_| q0, |_| Vector3::zeros(), Vector3::zeros(), extra);
    let (f, on) = run(AdaptiveParams::default(), &s[..4500]);
    let no = AdaptiveParams { mag_rejection: false, ..AdaptiveParams::default() };
    let (_, off) = run(no, &s[..4500]);
    assert!(f.mag_disturbed());
    let (e_on, e_off) = (on[4499].angle_to(&truth[4499]).to_degrees(), off[4499].angle_to(&truth[4499]).to_degrees());
    assert!(e_on < 0.5, "with rejection {e_on}");
    assert!(e_off > 5.0, "without rejection {e_off}");
}

#[test]
fn separate_heading_keeps_inclination_free_of_magnetic_errors() {
    // A field that is wrong in dip (reference learned, then dip changes by 8 degrees below
    // the rejection threshold): the separate heading correction never tilts the estimate.
    let q0 = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
    let extra = |t: f64| if t > 20.0 { Vector3::new(0.0, -5.0, -3.0) } else { Vector3::zeros() };
    let (s, truth) = synth(6000, move |_| q0, |_| Vector3::zeros(), Vector3::zeros(), extra);
    let incl = |q: &UnitQuaternion<f64>, t: &UnitQuaternion<f64>| {
        let up = (q * Vector3::z()).angle(&(t * Vector3::z()));
        up.to_degrees()
    };
    let mut p = AdaptiveParams { mag_rejection: false, ..AdaptiveParams::default() };
    let (_, sep) = run(p, &s);
    p.separate_heading = false;
    let (_, joint) = run(p, &s);
    let (a, b) = (incl(&sep[5999], &truth[5999]), incl(&joint[5999], &truth[5999]));
    // The joint correction tilts q_acc by one step's share of the 8° dip error (k·8° =
    // 0.0067° at tau_mag 12 s, 100 Hz); the next accelerometer step levels it again, so the
    // tilt stays at that size. The separate correction never tilts at all.
    assert!(a < 1e-6, "separate {a}");
    assert!(b > 0.003 && b > 1000.0 * a, "joint {b} vs separate {a}");
}

#[test]
fn resume_equals_straight_run() {
    let (s, _) = rest_then_turn(1000, 3.0, 1.5, Vector3::new(0.01, 0.0, -0.01));
    let (straight, _) = run(AdaptiveParams::default(), &s);
    let (half, _) = run(AdaptiveParams::default(), &s[..500]);
    let mut resumed = Adaptive::new(AdaptiveParams::default(), Init::Fqa);
    resumed.set_state(half.state()).unwrap();
    for x in &s[500..] {
        resumed.update(x, DT);
    }
    assert_eq!(straight.quaternion(), resumed.quaternion());
    assert_eq!(straight.state(), resumed.state());
}

#[test]
fn reset_rebuilds_the_start() {
    let (s, _) = rest_then_turn(300, 1.0, 1.0, Vector3::zeros());
    let (mut f, _) = run(AdaptiveParams::default(), &s);
    f.reset();
    let g = Adaptive::<f64>::new(AdaptiveParams::default(), Init::Fqa);
    assert_eq!(f.state(), g.state());
}

#[test]
fn f32_agrees_with_f64() {
    let (s, _) = rest_then_turn(6000, 10.0, 2.0, Vector3::new(0.005, -0.004, 0.003));
    let (f, _) = run(AdaptiveParams::default(), &s);
    let mut g = Adaptive::<f32>::new(AdaptiveParams::default(), Init::Fqa);
    for x in &s {
        let c = |v: Vector3<f64>| v.map(|e| e as f32);
        g.update(&Sample { gyr: c(x.gyr), acc: c(x.acc), mag: x.mag.map(c) }, DT as f32);
    }
    let e = f.quaternion().angle_to(&g.quaternion().cast::<f64>()).to_degrees();
    assert!(e < 0.05, "f32 vs f64 {e} deg");
}

#[test]
fn every_lever_combination_tracks_a_turn() {
    let (s, truth) = rest_then_turn(3000, 5.0, 1.0, Vector3::new(0.003, 0.002, -0.002));
    for bits in 0..64u32 {
        let on = |k: u32| bits & (1 << k) != 0;
        let p = AdaptiveParams {
            rest_bias: on(0),
            motion_bias: on(1),
            acc_rejection: on(2),
            separate_heading: on(3),
            mag_rejection: on(4),
            motion_gains: on(5),
            ..AdaptiveParams::default()
        };
        let (_, out) = run(p, &s);
        let e = max_err_deg(&out, &truth, 0);
        assert!(e < 3.0, "levers {bits:06b}: {e}");
    }
}

#[test]
fn six_axis_samples_run_imu_only() {
    let (s, _) = rest_then_turn(500, 1.0, 1.0, Vector3::zeros());
    let mut f = Adaptive::new(AdaptiveParams::default(), Init::Identity);
    for x in &s {
        assert_eq!(f.update(&Sample { mag: None, ..*x }, DT), Step::ImuOnly);
    }
    assert_eq!(f.diagnostics().mag_degraded, 0);
}

#[test]
fn offline_beats_online_with_an_offset_that_changes() {
    // Rest, turn, rest, turn, rest with an offset that changes between the rests: the
    // offline estimate takes the offset of every rest phase and uses the future.
    let axis = Vector3::new(0.1, 0.4, 1.0).normalize();
    let q0 = UnitQuaternion::from_euler_angles(-0.1, 0.15, 1.0);
    let moving = |t: f64| (10.0..40.0).contains(&t) || (50.0..80.0).contains(&t);
    let angle = move |t: f64| 0.7 * ((t.clamp(10.0, 40.0) - 10.0) + (t.clamp(50.0, 80.0) - 50.0));
    let n = 9000;
    let (mut s, truth) = synth(
        n,
        move |t| q0 * UnitQuaternion::from_scaled_axis(axis * angle(t)),
        move |t| if moving(t) { axis * 0.7 } else { Vector3::zeros() },
        Vector3::zeros(),
        |_| Vector3::zeros(),
    );
    for (i, x) in s.iter_mut().enumerate() {
        let t = i as f64 * DT;
        x.gyr += Vector3::new(0.004, -0.006, 0.01) * (t / 90.0); // slowly drifting offset
    }
    let p = AdaptiveParams::default();
    let (_, online) = run(p, &s);
    let mut out = vec![UnitQuaternion::identity(); n];
    let mut var = vec![0.0; n];
    let mut bias = vec![Vector3::zeros(); n];
    let mut rest = vec![false; n];
    let mut scratch = OfflineScratch { var: &mut var, bias: &mut bias, rest: &mut rest };
    let r = estimate_offline(&p, Init::Fqa, &s, Dt::Fixed(DT), &mut scratch, &mut out);
    assert_eq!(r.n, n);
    assert_eq!(r.rest_phases, 3);
    let rms = |e: &[UnitQuaternion<f64>]| {
        let v: Vec<f64> = e.iter().zip(&truth).map(|(a, b)| a.angle_to(b).to_degrees().powi(2)).collect();
        (v.iter().sum::<f64>() / v.len() as f64).sqrt()
    };
    let (on, off) = (rms(&online), rms(&out));
    assert!(off < 0.7 * on, "offline {off} vs online {on}");
}

#[test]
fn offline_handles_short_and_mismatched_slices() {
    let p = AdaptiveParams::<f32>::default();
    let s = [Sample::marg([0.1f32, 0.0, 0.0], [0.0, 0.0, 9.81], [0.0, 20.0, -40.0]); 5];
    let mut out = [UnitQuaternion::identity(); 3];
    let mut var = [0.0f32; 4];
    let mut bias = [Vector3::zeros(); 5];
    let mut rest = [false; 5];
    let mut scratch = OfflineScratch { var: &mut var, bias: &mut bias, rest: &mut rest };
    assert_eq!(estimate_offline(&p, Init::Fqa, &s, Dt::Fixed(0.01), &mut scratch, &mut out).n, 3);
    assert!(out.iter().all(|q| q.coords.iter().all(|v| v.is_finite())));
    let mut empty: [UnitQuaternion<f32>; 0] = [];
    assert_eq!(estimate_offline(&p, Init::Fqa, &s, Dt::Fixed(0.01), &mut scratch, &mut empty).n, 0);
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -50.0..50.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(1e300),
        1 => Just(-1e-300),
    ]
}

fn any_sample() -> impl Strategy<Value = (Sample<f64>, f64)> {
    (proptest::array::uniform9(any_f64()), any::<bool>(), prop_oneof![3 => Just(0.01), 1 => any_f64()]).prop_map(
        |(v, has_mag, dt)| {
            let s = Sample {
                gyr: Vector3::new(v[0], v[1], v[2]),
                acc: Vector3::new(v[3], v[4], v[5]),
                mag: has_mag.then(|| Vector3::new(v[6], v[7], v[8])),
            };
            (s, dt)
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]
    #[test]
    fn never_panics_never_nan(seq in proptest::collection::vec(any_sample(), 1..200), levers in 0u32..64) {
        let on = |k: u32| levers & (1 << k) != 0;
        let p = AdaptiveParams {
            rest_bias: on(0), motion_bias: on(1), acc_rejection: on(2),
            separate_heading: on(3), mag_rejection: on(4), motion_gains: on(5),
            ..AdaptiveParams::default()
        };
        let mut f = Adaptive::new(p, Init::Fqa);
        let mut g = Adaptive::<f32>::new(AdaptiveParams::default(), Init::Identity);
        for (s, dt) in &seq {
            f.update(s, *dt);
            prop_assert!(f.quaternion().coords.iter().all(|v| v.is_finite()));
            prop_assert!(f.bias().iter().all(|v| v.is_finite()));
            let c = |v: Vector3<f64>| v.map(|e| e as f32);
            g.update(&Sample { gyr: c(s.gyr), acc: c(s.acc), mag: s.mag.map(c) }, *dt as f32);
            prop_assert!(g.quaternion().coords.iter().all(|v| v.is_finite()));
        }
        let d = f.diagnostics();
        prop_assert_eq!((d.updates + d.skipped) as usize, seq.len());
        let n = seq.len();
        let s: Vec<Sample<f64>> = seq.iter().map(|x| x.0).collect();
        let mut out = vec![UnitQuaternion::identity(); n];
        let mut var = vec![0.0; n];
        let mut bias = vec![Vector3::zeros(); n];
        let mut rest = vec![false; n];
        let mut scratch = OfflineScratch { var: &mut var, bias: &mut bias, rest: &mut rest };
        estimate_offline(&p, Init::Fqa, &s, Dt::Fixed(0.01), &mut scratch, &mut out);
        prop_assert!(out.iter().all(|q| q.coords.iter().all(|v| v.is_finite())));
    }
}

/// A value of one axis inside the filter's no-rollback envelope (±`max`): ordinary values,
/// zeros, the envelope's edges, tiny ones.
fn inside(max: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -max / 100.0..max / 100.0,
        2 => -max..max,
        1 => Just(0.0),
        1 => Just(max),
        1 => Just(-max),
        1 => Just(1e-300),
    ]
}

fn envelope_sample() -> impl Strategy<Value = (Sample<f64>, f64)> {
    (
        [inside(1e3), inside(1e3), inside(1e3)],
        [inside(1e4), inside(1e4), inside(1e4)],
        prop::option::of([inside(1e4), inside(1e4), inside(1e4)]),
        prop_oneof![4 => Just(0.01), 2 => 1e-4..0.05f64, 1 => 0.05..1.0f64, 1 => Just(1.0), 1 => Just(1e-9)],
    )
        .prop_map(|(g, a, m, dt)| {
            let v = |x: [f64; 3]| Vector3::new(x[0], x[1], x[2]);
            (Sample { gyr: v(g), acc: v(a), mag: m.map(v) }, dt)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
    /// Inside the envelope the filter keeps no rollback point (filter.rs `within_envelope`):
    /// no step there may fail, whatever the mechanisms on, in f64 and f32.
    #[test]
    fn inside_the_envelope_no_step_fails(seq in proptest::collection::vec(envelope_sample(), 1..300), levers in 0u32..4096) {
        let on = |k: u32| levers & (1 << k) != 0;
        let p = AdaptiveParams {
            rest_bias: !on(0), motion_bias: !on(1), acc_rejection: on(2), separate_heading: !on(3),
            mag_rejection: !on(4), motion_gains: on(5), saturation_stage: !on(6), bridge_gyro: on(7),
            bridge_check: !on(8), mag_hard_iron: !on(9), mag_soft_iron: !on(10), skip_clipped_acc: on(11),
            ..AdaptiveParams::default()
        };
        let p32 = AdaptiveParams::<f32> {
            rest_bias: p.rest_bias, motion_bias: p.motion_bias, acc_rejection: p.acc_rejection,
            separate_heading: p.separate_heading, mag_rejection: p.mag_rejection, motion_gains: p.motion_gains,
            saturation_stage: p.saturation_stage, bridge_gyro: p.bridge_gyro, bridge_check: p.bridge_check,
            mag_hard_iron: p.mag_hard_iron, mag_soft_iron: p.mag_soft_iron, skip_clipped_acc: p.skip_clipped_acc,
            ..AdaptiveParams::default()
        };
        let mut f = Adaptive::new(p, Init::Fqa);
        let mut g = Adaptive::<f32>::new(p32, Init::Fqa);
        for (i, (s, dt)) in seq.iter().enumerate() {
            let failed = Step::Skipped(SkipReason::NonFiniteResult);
            prop_assert_ne!(f.update(s, *dt), failed, "f64 sample {}", i);
            let c = |v: Vector3<f64>| v.map(|e| e as f32);
            prop_assert_ne!(g.update(&Sample { gyr: c(s.gyr), acc: c(s.acc), mag: s.mag.map(c) }, *dt as f32), failed, "f32 sample {}", i);
        }
    }
}

#[test]
fn without_magnetometer_the_motion_offset_uses_its_own_variance() {
    // No rest: only the in-motion measurement sees the offset. Without a magnetometer it
    // uses `bias_sigma_motion_6d` (0 = no update), with one `bias_sigma_motion`.
    let offset = Vector3::new(0.01, -0.007, 0.004);
    let (s9, _) = rest_then_turn(6000, 0.0, 0.5, offset);
    let s6: Vec<_> = s9.iter().map(|x| Sample { mag: None, ..*x }).collect();
    let none_6d = AdaptiveParams { bias_sigma_motion_6d: 0.0, ..AdaptiveParams::default() };
    let err = |p: AdaptiveParams<f64>, s: &[Sample<f64>]| (run(p, s).0.bias() - offset).norm() / offset.norm();
    let (e6, e6_none) = (err(AdaptiveParams::default(), &s6), err(none_6d, &s6));
    let (e9, e9_none) = (err(AdaptiveParams::default(), &s9), err(none_6d, &s9));
    assert_eq!(e6_none, 1.0, "6D without the update: the estimate stays at zero");
    assert!(e6 < 0.45, "6D default: relative offset error {e6}"); // measured 0.29
    assert_eq!(e9, e9_none, "9D ignores bias_sigma_motion_6d");
    assert!(e9 < 0.1, "9D: relative offset error {e9}"); // measured 0.021
}

/// A sensor tumbling about two axes at once (every direction of the field is seen), with a
/// hard-iron offset `o` on its magnetometer: `q(t) = q0 ⊗ exp(α t e₁) ⊗ exp(β t e₂)`, body
/// rate `B(t)⁻¹ α e₁ + β e₂`.
fn tumbling_with_hard_iron(n: usize, o: Vector3<f64>) -> (Vec<Sample<f64>>, Vec<UnitQuaternion<f64>>) {
    tumbling_with_iron(n, Matrix3::identity(), o)
}

/// The same with soft iron too: the magnetometer reads `a m + o`.
fn tumbling_with_iron(n: usize, a: Matrix3<f64>, o: Vector3<f64>) -> (Vec<Sample<f64>>, Vec<UnitQuaternion<f64>>) {
    let (e1, e2) = (Vector3::new(0.2, 1.0, 0.1).normalize(), Vector3::new(1.0, -0.3, 0.4).normalize());
    let (alpha, beta) = (0.35, 0.6);
    let q0 = UnitQuaternion::from_euler_angles(0.2, -0.1, 0.7);
    let b = move |t: f64| UnitQuaternion::from_scaled_axis(e2 * beta * t);
    let (mut s, truth) = synth(
        n,
        move |t| q0 * UnitQuaternion::from_scaled_axis(e1 * alpha * t) * b(t),
        move |t| b(t).inverse_transform_vector(&(e1 * alpha)) + e2 * beta,
        Vector3::zeros(),
        |_| Vector3::zeros(),
    );
    for x in &mut s {
        x.mag = x.mag.map(|m| a * m + o);
    }
    (s, truth)
}

#[test]
fn hard_iron_offset_is_found_and_removed() {
    let o = Vector3::new(12.0, -8.0, 15.0);
    let (s, truth) = tumbling_with_hard_iron(15_000, o);
    let (f, with) = run(AdaptiveParams::default(), &s);
    let (g, without) = run(AdaptiveParams { mag_hard_iron: false, ..Default::default() }, &s);
    assert!((f.mag_offset() - o).norm() < 0.5, "offset {:?}", f.mag_offset());
    assert_eq!(g.mag_offset(), Vector3::zeros());
    let (e_with, e_without) = (max_err_deg(&with, &truth, 10_000), max_err_deg(&without, &truth, 10_000));
    eprintln!("hard iron: last 50 s max error {e_with:.2}° with the fit, {e_without:.2}° without");
    assert!(e_with < 2.0 && e_with < 0.3 * e_without, "last 50 s: {e_with:.2}° with the fit, {e_without:.2}° without");
    // A calibrated magnetometer: no offset is applied, the estimate is the same.
    let (s, truth) = tumbling_with_hard_iron(15_000, Vector3::zeros());
    let (f, with) = run(AdaptiveParams::default(), &s);
    let (_, without) = run(AdaptiveParams { mag_hard_iron: false, ..Default::default() }, &s);
    assert_eq!(f.mag_offset(), Vector3::zeros());
    assert_eq!(max_err_deg(&with, &truth, 0), max_err_deg(&without, &truth, 0));
}

/// Scale errors of 5-8 % and cross-axis terms of 3 % with the offset: the ellipsoid fit
/// removes the heading error the sphere leaves (it turns with the orientation).
#[test]
fn soft_iron_is_found_and_removed() {
    let a = Matrix3::new(1.08, 0.03, -0.02, 0.03, 0.95, 0.03, -0.02, 0.03, 1.0);
    let o = Vector3::new(12.0, -8.0, 15.0);
    let (s, truth) = tumbling_with_iron(15_000, a, o);
    let (f, with) = run(AdaptiveParams::default(), &s);
    let (g, sphere) = run(AdaptiveParams { mag_soft_iron: false, ..Default::default() }, &s);
    assert!((f.mag_offset() - o).norm() < 0.5, "offset {:?}", f.mag_offset());
    let sa = f.mag_soft_iron() * a;
    assert!((sa / (sa.trace() / 3.0) - Matrix3::identity()).abs().max() < 0.01, "S a = {sa}");
    assert_eq!(g.mag_soft_iron(), Matrix3::identity());
    let (e_with, e_sphere) = (max_err_deg(&with, &truth, 10_000), max_err_deg(&sphere, &truth, 10_000));
    eprintln!("soft iron: last 50 s max error {e_with:.2}° with the ellipsoid, {e_sphere:.2}° with the sphere");
    assert!(
        e_with < 1.0 && e_with < 0.5 * e_sphere,
        "last 50 s: {e_with:.2}° with the ellipsoid, {e_sphere:.2}° sphere"
    );
}
