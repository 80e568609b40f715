//! The adaptive filter with its saturation stage (issue 11, docs/sport.md) on a constructed
//! case: one half-sine swing about a horizontal axis, 12 rad/s peak over 0.5 s (218.9°),
//! with the gyroscope clipped at a 5 rad/s rail (the same swing as the stage's own
//! constructed case in `tests/saturation.rs`). The clipped integration loses 95° of tilt;
//! with the stage the filter finds the clip in the data (no full scale given), knows its
//! orientation is uncertain and takes the inclination back from the accelerometer at the
//! next quasi-static samples, where the filter without the stage needs its 3.5 s time
//! constant. Without clipping the stage changes nothing, bit for bit.

use drift_core::nalgebra::{self, UnitQuaternion, Vector3};
use drift_core::{Adaptive, AdaptiveParams, Init, Real, Sample};

const DT: f64 = 0.005;
const G: f64 = 9.81;
const REST_BEFORE: f64 = 3.0;
const SWING: f64 = 0.5;
const REST_AFTER: f64 = 4.0;

/// One sample of the take: true angular rate about x (rad/s) and the true orientation
/// (sensor → ENU, a rotation about x by the angle so far); the sensor sits on the axis, so
/// the accelerometer measures gravity only.
fn take(peak: f64) -> Vec<(f64, UnitQuaternion<f64>)> {
    let n = ((REST_BEFORE + SWING + REST_AFTER) / DT).round() as usize;
    let mut angle = 0.0;
    (0..n)
        .map(|i| {
            let t = i as f64 * DT - REST_BEFORE;
            let w = if (0.0..SWING).contains(&t) { peak * (core::f64::consts::PI * t / SWING).sin() } else { 0.0 };
            // The rate is constant over the step: the orientation after it.
            angle += w * DT;
            (w, UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle))
        })
        .collect()
}

/// Runs the filter over the take with the gyroscope clipped at `rail` (rad/s; none when
/// infinite); returns the inclination error (°) after each sample and the filter.
fn run<T: Real>(p: AdaptiveParams<T>, peak: f64, rail: f64) -> (Vec<f64>, Adaptive<T>) {
    let mut f = Adaptive::new(p, Init::Fqa);
    let mut err = Vec::new();
    for (w, q) in take(peak) {
        let up = q.inverse_transform_vector(&Vector3::z());
        let acc = up * G;
        let g = [T::lit(w.clamp(-rail, rail)), T::zero(), T::zero()];
        f.update(&Sample::imu(g, [T::lit(acc.x), T::lit(acc.y), T::lit(acc.z)]), T::lit(DT));
        let [a, b, c, d] = f.wxyz().map(|v| v.to_f64());
        let est = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(a, b, c, d));
        let up_est = est.inverse_transform_vector(&Vector3::z());
        err.push(up_est.angle(&up).to_degrees());
    }
    (err, f)
}

fn index_after_swing(t: f64) -> usize {
    ((REST_BEFORE + SWING + t) / DT).round() as usize
}

fn without_stage<T: Real>() -> AdaptiveParams<T> {
    AdaptiveParams { saturation_stage: false, ..AdaptiveParams::default() }
}

#[test]
fn a_clipped_swing_is_recovered_from_the_accelerometer_within_a_second() {
    let (with, f) = run::<f64>(AdaptiveParams::default(), 12.0, 5.0);
    let (without, _) = run::<f64>(without_stage(), 12.0, 5.0);
    // The clip was found in the data and counted: 0.36 s at the rail = 73 samples, the first
    // few of the plateau before the rail is confirmed excepted.
    let d = f.saturation_diagnostics();
    assert!((60..=74).contains(&d.gyro.samples), "clipped samples counted: {d:?}");
    assert_eq!(d.gyro.intervals, 1, "{d:?}");
    assert_eq!(d.acc.samples, 0, "{d:?}");
    // Without the stage the clip leaves the inclination 90° off, and one second later the
    // 3.5 s low-pass is still on its way. With it the first quasi-static samples (the tail
    // of the swing, below 0.2 rad/s in this filter) re-seed the accelerometer filter: the
    // inclination is back when the swing ends.
    let (end, i) = (index_after_swing(0.0), index_after_swing(1.0));
    assert!(without[end] > 60.0 && without[i] > 20.0, "without the stage: {:.2}°, {:.2}°", without[end], without[i]);
    assert!(with[end] < 2.0 && with[i] < 2.0, "with the stage: {:.2}°, {:.2}°", with[end], with[i]);
    // And it stays closer to the truth to the end of the take.
    let last = with.len() - 1;
    assert!(with[last] < 0.5 && with[last] < without[last], "{:.3}° vs {:.3}°", with[last], without[last]);
    // f32 the same.
    let (with32, _) = run::<f32>(AdaptiveParams::default(), 12.0, 5.0);
    assert!(with32[i] < 2.0, "f32: {:.2}°", with32[i]);
}

#[test]
fn the_bridged_rate_is_an_option_that_also_recovers() {
    let p = AdaptiveParams { bridge_gyro: true, ..AdaptiveParams::default() };
    let (with, f) = run::<f64>(p, 12.0, 5.0);
    assert!(f.saturation_diagnostics().bridged > 0);
    let i = index_after_swing(1.0);
    assert!(with[i] < 2.0, "bridged: {:.2}° 1 s after the swing", with[i]);
}

#[test]
fn without_clipping_the_stage_changes_nothing() {
    // The same swing at 3.5 rad/s peak, below the smallest learnable rail: nothing is
    // clipped, so the output equals the filter's without the stage bit for bit.
    for rail in [f64::INFINITY, 5.0] {
        let (with, f) = run::<f64>(AdaptiveParams::default(), 3.5, rail);
        let (without, _) = run::<f64>(without_stage(), 3.5, rail);
        assert_eq!(f.saturation_diagnostics().gyro.samples, 0);
        assert!(with.iter().zip(&without).all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}

/// The same swing about the vertical axis, with a magnetometer (field 20 µT north, 40 µT
/// down, ENU), after 13 s at rest (the filter's fast magnetometer start is over). The clip
/// loses heading, which the accelerometer cannot see; returns the heading error (°) after
/// each sample.
fn run_yaw<T: Real>(p: AdaptiveParams<T>, peak: f64, rail: f64) -> Vec<f64> {
    const BEFORE: f64 = 13.0;
    let field = Vector3::new(0.0, 20.0, -40.0);
    let mut f = Adaptive::new(p, Init::Fqa);
    let n = ((BEFORE + SWING + REST_AFTER) / DT).round() as usize;
    let mut yaw: f64 = 0.0;
    (0..n)
        .map(|i| {
            let t = i as f64 * DT - BEFORE;
            let w = if (0.0..SWING).contains(&t) { peak * (core::f64::consts::PI * t / SWING).sin() } else { 0.0 };
            yaw += w * DT;
            let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
            let m = q.inverse_transform_vector(&field);
            let l = T::lit;
            f.update(
                &Sample::marg(
                    [l(0.0), l(0.0), l(w.clamp(-rail, rail))],
                    [l(0.0), l(0.0), l(G)],
                    [l(m.x), l(m.y), l(m.z)],
                ),
                l(DT),
            );
            let [a, b, c, d] = f.wxyz().map(|v| v.to_f64());
            let est = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(a, b, c, d));
            est.angle_to(&q).to_degrees()
        })
        .collect()
}

#[test]
fn the_heading_a_clip_lost_comes_back_from_the_magnetometer() {
    let start = ((13.0 + SWING) / DT).round() as usize;
    let at = |t: f64| start + (t / DT).round() as usize;
    let with = run_yaw::<f64>(AdaptiveParams::default(), 12.0, 5.0);
    let with32 = run_yaw::<f32>(AdaptiveParams::default(), 12.0, 5.0);
    let no_restart = AdaptiveParams { recovery_mag_restart: f64::INFINITY, ..AdaptiveParams::default() };
    let gains = run_yaw(no_restart, 12.0, 5.0);
    let slow = run_yaw(AdaptiveParams { recovery_tau_mag_min: f64::INFINITY, ..no_restart }, 12.0, 5.0);
    let clean = run_yaw::<f64>(AdaptiveParams::default(), 12.0, f64::INFINITY);
    // Without clipping the swing costs nothing; clipped, the heading is ~93° off at the end
    // of the swing without the restart.
    assert!(clean[at(0.0)] < 1.0 && clean[at(2.0)] < 1.0, "unclipped: {:.2}°", clean[at(2.0)]);
    assert!(gains[at(0.0)] > 60.0 && slow[at(0.0)] > 60.0, "{:.1}° / {:.1}°", gains[at(0.0)], slow[at(0.0)]);
    // With the heading's own 12 s time constant most of it is still missing 2 s later; the
    // shortened time constants of the recovery (`tau_mag / 2^k`) bring part of it back
    // while the clip's uncertainty lasts.
    assert!(slow[at(2.0)] > 70.0, "no heading recovery: {:.1}° 2 s after", slow[at(2.0)]);
    assert!(gains[at(2.0)] < slow[at(2.0)] - 20.0, "{:.1}° vs {:.1}°", gains[at(2.0)], slow[at(2.0)]);
    // The clip's angle (~1.6 rad) is far above `recovery_mag_restart`: the heading restarts
    // from the field at the first quasi-static sample (the swing's tail) and is back when
    // the swing ends. f32 the same.
    assert!(with[at(0.0)] < 1.0 && with[at(REST_AFTER - 0.1)] < 1.0, "restart: {:.2}°", with[at(0.0)]);
    assert!(with32[at(0.0)] < 1.0 && with32[at(REST_AFTER - 0.1)] < 1.0, "f32: {:.2}°", with32[at(0.0)]);
}

/// A sensor that does not turn (true orientation the identity, gyroscope exactly zero)
/// but is shaken along x: every `period` s a push of `push` m/s² for `width` s, balanced by
/// a constant pull for the rest of the period (the linear acceleration averages to zero,
/// so the specific force averages to gravity); the accelerometer clips at 20 m/s². Returns
/// the inclination error (°) after each sample.
fn run_shaken(p: AdaptiveParams<f64>, period: f64, width: f64, push: f64) -> Vec<f64> {
    let pull = -push * width / (period - width);
    let mut f = Adaptive::new(p, Init::Fqa);
    let n = (25.0 / DT).round() as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 * DT;
            let ax = if t < 5.0 {
                0.0
            } else if (t - 5.0) % period < width {
                push
            } else {
                pull
            };
            let acc = [ax.clamp(-20.0, 20.0), 0.0, G];
            f.update(&Sample::imu([0.0; 3], acc), DT);
            let [a, b, c, d] = f.wxyz();
            let est = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(a, b, c, d));
            est.inverse_transform_vector(&Vector3::z()).angle(&Vector3::z()).to_degrees()
        })
        .collect()
}

#[test]
fn densely_clipped_accelerometer_samples_do_not_tilt_the_estimate() {
    let known = |skip: bool| {
        let mut p = AdaptiveParams { skip_clipped_acc: skip, ..AdaptiveParams::default() };
        p.saturation.acc.full_scale = Some(20.0);
        p
    };
    // 30 % of the samples clipped: each push loses 20 m/s² × 0.15 s, the mean specific
    // force tilts by atan(6 / 9.81) = 31°.
    let with = run_shaken(known(true), 0.5, 0.15, 40.0);
    let without = run_shaken(known(false), 0.5, 0.15, 40.0);
    let last = with.len() - 1;
    assert!(without[last] > 15.0, "without the hold: {:.1}°", without[last]);
    assert!(with[last] < 2.0, "with the hold: {:.2}°", with[last]);
    // One short clipped push every 2 s (1 % of the samples): the accelerometer stays in,
    // bit for bit.
    let sparse = run_shaken(known(true), 2.0, 0.02, 40.0);
    let sparse_without = run_shaken(known(false), 2.0, 0.02, 40.0);
    assert!(sparse.iter().zip(&sparse_without).all(|(a, b)| a.to_bits() == b.to_bits()));
}

/// The true orientation of a sample and whether the sensor turns.
type Truth = (UnitQuaternion<f64>, bool);

/// Six yaw swings (the half sine of `run_yaw`), each clipped at 5 rad/s and followed by 2 s
/// at rest, with a magnetometer, after 3 s at rest; no gyroscope offset. The samples and,
/// per sample, the true orientation and whether it turns.
fn swings() -> (Vec<Sample<f64>>, Vec<Truth>) {
    const REST_BETWEEN: f64 = 2.0;
    let field = Vector3::new(0.0, 20.0, -40.0);
    let (mut s, mut truth) = (Vec::new(), Vec::new());
    let mut yaw: f64 = 0.0;
    let n = ((3.0 + 6.0 * (SWING + REST_BETWEEN)) / DT).round() as usize;
    for i in 0..n {
        let t = i as f64 * DT - 3.0;
        let local = t.rem_euclid(SWING + REST_BETWEEN);
        let w = if t >= 0.0 && local < SWING { 12.0 * (core::f64::consts::PI * local / SWING).sin() } else { 0.0 };
        yaw += w * DT;
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
        let m = q.inverse_transform_vector(&field);
        s.push(Sample::marg([0.0, 0.0, w.min(5.0)], [0.0, 0.0, G], [m.x, m.y, m.z]));
        truth.push((q, w != 0.0));
    }
    (s, truth)
}

/// RMS of the orientation error (°) of `est` against the truth, over the quiet samples.
fn rms_quiet(est: &[UnitQuaternion<f64>], truth: &[Truth]) -> f64 {
    let e: Vec<f64> =
        est.iter().zip(truth).filter(|(_, (_, moving))| !moving).map(|(e, (q, _))| e.angle_to(q)).collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt().to_degrees()
}

#[test]
fn each_clip_of_a_quick_series_is_recovered() {
    let online = |p: AdaptiveParams<f64>| {
        let (s, truth) = swings();
        let mut f = Adaptive::new(p, Init::Fqa);
        let est: Vec<_> = s.iter().map(|x| (f.update(x, DT), f.quaternion()).1).collect();
        rms_quiet(&est, &truth)
    };
    // The second swing clips while the recovery of the first still runs: without the
    // re-arm its loss (~93° of heading) is never taken back.
    let rearmed = online(AdaptiveParams::default());
    let once = online(AdaptiveParams { rearm_recovery: false, ..AdaptiveParams::default() });
    assert!(once > 45.0, "one re-seed per recovery: {once:.1}°");
    assert!(rearmed < 5.0, "re-armed at every clip: {rearmed:.2}°");
}

/// Offline over `swings` with the refinement's bound `refine_max` (rad/s): the largest
/// offset (°/s) of a motion sample and the RMS error (°) over the quiet samples.
fn offline_swings(refine_max: f64) -> (f64, f64) {
    use drift_core::advanced::{estimate_offline, OfflineScratch};
    use drift_core::Dt;
    let (s, truth) = swings();
    let n = s.len();
    let p = AdaptiveParams { offline_refine_max: refine_max, ..AdaptiveParams::default() };
    let (mut out, mut var) = (vec![UnitQuaternion::identity(); n], vec![0.0; n]);
    let (mut bias, mut rest) = (vec![Vector3::zeros(); n], vec![false; n]);
    let mut scratch = OfflineScratch { var: &mut var, bias: &mut bias, rest: &mut rest };
    estimate_offline(&p, Init::Fqa, &s, Dt::Fixed(DT), &mut scratch, &mut out);
    let worst = truth.iter().zip(&bias).filter(|((_, moving), _)| *moving).map(|(_, b)| b.norm()).fold(0.0, f64::max);
    (worst.to_degrees(), rms_quiet(&out, &truth))
}

#[test]
fn the_offline_refinement_does_not_read_a_clip_as_an_offset() {
    // The clipped excess is a mean correction rate of degrees per second over the motion
    // samples; read as an offset it turns every swing.
    let (bound, err) = offline_swings(AdaptiveParams::<f64>::default().offline_refine_max);
    let (free, err_free) = offline_swings(f64::INFINITY);
    assert!(free > 5.0, "without the bound the refinement shifts the offset by {free:.2} °/s");
    assert!(bound < 0.1, "with it: {bound:.3} °/s");
    assert!(err < 5.0 && err < 0.5 * err_free, "{err:.2}° vs {err_free:.2}°");
}

/// The swing of `take` clipped at 5 rad/s, followed by a linear acceleration across gravity
/// that dies out over 50 ms (2 m/s² at the swing's end: `|a|` is within 0.5 m/s² of g, so
/// the first still samples pass the stage's quasi-static test 11.5° off the vertical).
/// Returns the inclination error (°) 0.5 s after the swing.
fn reseed_after_a_settling_push(p: AdaptiveParams<f64>) -> f64 {
    let mut f = Adaptive::new(p, Init::Fqa);
    let mut err = Vec::new();
    for (i, (w, q)) in take(12.0).into_iter().enumerate() {
        let t = i as f64 * DT - REST_BEFORE - SWING;
        let push = if t >= 0.0 { 2.0 * (-t / 0.05).exp() } else { 0.0 };
        let f_earth = Vector3::new(0.0, push, G);
        let acc = q.inverse_transform_vector(&f_earth);
        f.update(&Sample::imu([w.clamp(-5.0, 5.0), 0.0, 0.0], [acc.x, acc.y, acc.z]), DT);
        let up = q.inverse_transform_vector(&Vector3::z());
        err.push(f.quaternion().inverse_transform_vector(&Vector3::z()).angle(&up).to_degrees());
    }
    err[index_after_swing(0.5)]
}

#[test]
fn the_reseed_averages_the_still_moment_instead_of_taking_its_first_sample() {
    let averaged = reseed_after_a_settling_push(AdaptiveParams::default());
    let single = reseed_after_a_settling_push(AdaptiveParams { recovery_average_t: 0.0, ..AdaptiveParams::default() });
    assert!(single > 5.0, "the first still sample's tilt stays: {single:.2}°");
    assert!(averaged < 1.5 && averaged < 0.25 * single, "averaged: {averaged:.2}° against {single:.2}°");
}

/// The swing of `take` clipped at 5 rad/s, with a magnetometer, followed by 1.5 s of a turn
/// about the vertical at 1.2 rad/s (never quasi-static) while the sensor is shaken
/// horizontally (±4 m/s² at 3.3 Hz), then 2 s at rest. Offline with `offline_clip_blend`
/// `w`: the RMS error (°) over the turn.
fn offline_after_a_clip(w: f64) -> f64 {
    use drift_core::advanced::{estimate_offline, OfflineScratch};
    use drift_core::Dt;
    let field = Vector3::new(0.0, 20.0, -40.0);
    let (mut s, mut truth) = (Vec::new(), Vec::new());
    let (mut angle, mut yaw): (f64, f64) = (0.0, 0.0);
    let n = ((REST_BEFORE + SWING + 1.5 + 2.0) / DT).round() as usize;
    for i in 0..n {
        let t = i as f64 * DT - REST_BEFORE;
        let turning = (SWING..SWING + 1.5).contains(&t);
        let tilt_rate = if (0.0..SWING).contains(&t) { 12.0 * (core::f64::consts::PI * t / SWING).sin() } else { 0.0 };
        let yaw_rate = if turning { 1.2 } else { 0.0 };
        angle += tilt_rate * DT;
        yaw += yaw_rate * DT;
        let tilt = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * tilt;
        // The body rate: the swing's about x, the turn's about the earth vertical.
        let w = Vector3::new(tilt_rate, 0.0, 0.0) + tilt.inverse_transform_vector(&Vector3::new(0.0, 0.0, yaw_rate));
        let shake = if turning { 4.0 * (2.0 * core::f64::consts::PI * 3.3 * t).sin() } else { 0.0 };
        let acc = q.inverse_transform_vector(&Vector3::new(shake, 0.0, G));
        let m = q.inverse_transform_vector(&field);
        s.push(Sample::marg(w.map(|x| x.clamp(-5.0, 5.0)).into(), [acc.x, acc.y, acc.z], [m.x, m.y, m.z]));
        truth.push((q, turning));
    }
    let p = AdaptiveParams { offline_clip_blend: w, ..AdaptiveParams::default() };
    let (mut out, mut var) = (vec![UnitQuaternion::identity(); n], vec![0.0; n]);
    let (mut bias, mut rest) = (vec![Vector3::zeros(); n], vec![false; n]);
    let mut scratch = OfflineScratch { var: &mut var, bias: &mut bias, rest: &mut rest };
    estimate_offline(&p, Init::Fqa, &s, Dt::Fixed(DT), &mut scratch, &mut out);
    let e: Vec<f64> = out.iter().zip(&truth).filter(|(_, (_, turn))| *turn).map(|(e, (q, _))| e.angle_to(q)).collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt().to_degrees()
}

#[test]
fn offline_the_pass_that_has_not_crossed_the_clip_carries_the_orientation_after_it() {
    let with = offline_after_a_clip(AdaptiveParams::<f64>::default().offline_clip_blend);
    let without = offline_after_a_clip(0.0);
    assert!(without > 5.0, "heading confidence only: {without:.2}°");
    assert!(with < 0.3 * without, "with the clip term: {with:.2}° against {without:.2}°");
}
