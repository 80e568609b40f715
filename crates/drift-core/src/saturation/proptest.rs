//! Bad input never breaks the saturation stage: over arbitrary values (NaN, ±inf, huge,
//! zero, subnormal, ordinary, plateaus at a rail) for every axis, the parameters, dt, the
//! up direction and an arbitrary resumed state, in f32 and f64, `update` never panics, a
//! finite gyro sample with a usable dt gives a finite corrected rate, and the uncertainty
//! stays finite and non-negative; `bridge_offline` never panics either.

use crate::nalgebra::{Quaternion, UnitQuaternion, Vector3};
use crate::saturation::bridge::{Clip, Phase};
use crate::saturation::shape::Edge;
use crate::saturation::{bridge_offline, OfflineBridgeScratch, Saturation, SaturationParams, SaturationState};
use crate::{Real, Sample};
use proptest::prelude::*;
use std::vec;
use std::vec::Vec;

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -50.0..50.0f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-3e38),
        1 => Just(f64::MAX),
        1 => Just(1e-310),
        1 => Just(5.0),
    ]
}

fn dt() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => 1e-3..0.02f64,
        1 => Just(0.0),
        1 => Just(-0.01),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e-40),
        1 => 0.1..1e3f64,
    ]
}

#[derive(Clone, Debug)]
struct Input {
    gyr: [f64; 3],
    acc: [f64; 3],
    mag: Option<[f64; 3]>,
    up: Option<[f64; 3]>,
    dt: f64,
}

fn input() -> impl Strategy<Value = Input> {
    // Plausible swings, samples held at a rail with a wobble (to open intervals), garbage.
    let swing = (
        [-30.0..30.0f64, -30.0..30.0, -30.0..30.0],
        [-200.0..200.0f64, -200.0..200.0, -200.0..200.0],
        prop::option::of([-60.0..60.0f64, -60.0..60.0, -60.0..60.0]),
        prop::option::of([-1.0..1.0f64, -1.0..1.0, -1.0..1.0]),
        1e-3..0.02f64,
    )
        .prop_map(|(gyr, acc, mag, up, dt)| Input { gyr, acc, mag, up, dt });
    let rail =
        (prop::sample::select(vec![5.0, -5.0, 8.7, 34.9]), -0.003..0.003f64, 1e-3..0.01f64).prop_map(|(r, w, dt)| {
            Input { gyr: [r * (1.0 + w), 1.0, -2.0], acc: [0.0, 0.0, 9.81], mag: None, up: Some([0.0, 0.0, 1.0]), dt }
        });
    let garbage = (
        [value(), value(), value()],
        [value(), value(), value()],
        prop::option::of([value(), value(), value()]),
        prop::option::of([value(), value(), value()]),
        dt(),
    )
        .prop_map(|(gyr, acc, mag, up, dt)| Input { gyr, acc, mag, up, dt });
    prop_oneof![4 => swing, 4 => rail, 1 => garbage]
}

fn params() -> impl Strategy<Value = SaturationParams<f64>> {
    let defaults = Just(SaturationParams::default());
    let weird = (
        prop::option::of(value()),
        [value(), value(), value(), value()],
        any::<u16>(),
        [value(), value(), value(), value(), value(), value()],
        [value(), value(), value(), value(), value(), value()],
    )
        .prop_map(|(fs, r, plateau, b, rec)| {
            let mut p = SaturationParams::default();
            p.gyro.full_scale = fs;
            p.acc.full_scale = fs.map(|v| v * 3.0);
            p.gyro.full_scale_margin = r[0];
            p.gyro.wobble = r[1];
            p.acc.wobble = r[1];
            p.gyro.min_rail = r[2];
            p.gyro.steepness = r[3];
            p.gyro.min_plateau = plateau;
            p.bridge.fit_t = b[0];
            p.bridge.first_clip_t = b[1];
            p.bridge.max_rate = b[2];
            p.bridge.lever_tau = b[3];
            p.bridge.min_explained = b[4];
            p.bridge.min_lever = b[5];
            p.recovery.impact_acc = rec[0];
            p.recovery.hold_t = rec[1];
            p.recovery.rel_uncertainty = rec[2];
            p.recovery.tau_quasi_static = rec[3];
            p.recovery.tau_motion = rec[4];
            p.offline.sigma_scale = rec[5];
            p.offline.max_stretch_t = rec[5].abs();
            p
        });
    prop_oneof![2 => defaults, 1 => weird]
}

fn v3<T: Real>(a: [f64; 3]) -> Vector3<T> {
    Vector3::new(T::lit(a[0]), T::lit(a[1]), T::lit(a[2]))
}

fn convert<T: Real>(p: &SaturationParams<f64>) -> SaturationParams<T> {
    let c = T::lit;
    let mut q = SaturationParams::<T>::default();
    q.gyro.full_scale = p.gyro.full_scale.map(c);
    q.acc.full_scale = p.acc.full_scale.map(c);
    q.gyro.full_scale_margin = c(p.gyro.full_scale_margin);
    q.gyro.wobble = c(p.gyro.wobble);
    q.acc.wobble = c(p.acc.wobble);
    q.gyro.min_rail = c(p.gyro.min_rail);
    q.gyro.steepness = c(p.gyro.steepness);
    q.gyro.min_plateau = p.gyro.min_plateau;
    q.bridge.fit_t = c(p.bridge.fit_t);
    q.bridge.first_clip_t = c(p.bridge.first_clip_t);
    q.bridge.max_rate = c(p.bridge.max_rate);
    q.bridge.lever_tau = c(p.bridge.lever_tau);
    q.bridge.min_explained = c(p.bridge.min_explained);
    q.bridge.min_lever = c(p.bridge.min_lever);
    q.recovery.impact_acc = c(p.recovery.impact_acc);
    q.recovery.hold_t = c(p.recovery.hold_t);
    q.recovery.rel_uncertainty = c(p.recovery.rel_uncertainty);
    q.recovery.tau_quasi_static = c(p.recovery.tau_quasi_static);
    q.recovery.tau_motion = c(p.recovery.tau_motion);
    q.offline.sigma_scale = c(p.offline.sigma_scale);
    q.offline.max_stretch_t = c(p.offline.max_stretch_t);
    q
}

fn sample<T: Real>(x: &Input) -> Sample<T> {
    Sample { gyr: v3(x.gyr), acc: v3(x.acc), mag: x.mag.map(v3) }
}

fn run<T: Real>(stage: &mut Saturation<T>, inputs: &[Input]) -> Result<(), TestCaseError> {
    for x in inputs {
        let s = sample::<T>(x);
        let up = x.up.map(v3::<T>);
        let dt = T::lit(x.dt);
        let b = stage.update_with_up(&s, dt, up.as_ref());
        let finite_in = s.gyr.iter().all(|v| v.finite()) && dt.finite() && dt > T::zero();
        if finite_in {
            prop_assert!(b.gyr.iter().all(|v| v.finite()), "{:?} -> {:?}", x, b.gyr);
        }
        prop_assert!(b.uncertainty.finite() && b.uncertainty >= T::zero(), "{:?}", b.uncertainty);
    }
    Ok(())
}

/// Overwrites every field of `s` that a resumed run could carry with values from `v`
/// (cycled), `n` and `q`.
pub(crate) fn scramble<T: Real>(s: &mut SaturationState<T>, v: &[f64], n: &[u16], q: [f64; 4]) {
    let mut i = 0;
    let mut next = || {
        i += 1;
        T::lit(v[i % v.len()])
    };
    let mut j = 0;
    let mut count = || {
        j += 1;
        n[j % n.len()]
    };
    for a in s.gyro_rails.axes.iter_mut().chain(s.acc_rails.axes.iter_mut()) {
        for c in [&mut a.pos, &mut a.neg] {
            c.max = next();
            c.rail = if count() % 3 == 0 { None } else { Some(next()) };
            c.run = count();
            c.lo = next();
            c.hi = next();
            c.entry = next();
        }
    }
    for r in [&mut s.gyro_rails, &mut s.acc_rails] {
        r.prev = [Vector3::new(next(), next(), next()), Vector3::new(next(), next(), next())];
        r.seen = count() as u8;
    }
    for b in &mut s.axes {
        for r in &mut b.ring {
            *r = next();
        }
        b.head = count() as u8;
        b.len = count() as u8;
        b.clip_t = next();
        let clip = Clip {
            sign: next(),
            rail_sum: next(),
            m: count(),
            entry: Edge { t: next(), s: next() },
            delivered: next(),
            delivered_g: Vector3::new(next(), next(), next()),
            moments: [Vector3::new(next(), next(), next()); 4],
            cap: next(),
            centripetal: count(),
            post: count() as u8,
        };
        b.phase = match count() % 3 {
            0 => Phase::Idle,
            1 => Phase::Clipped(clip),
            _ => Phase::Post(clip),
        };
    }
    s.lever.n = s.lever.n.map(|_| next());
    s.lever.b = Vector3::new(next(), next(), next());
    s.lever.yy = next();
    s.lever.w = next();
    s.recovery.sigma = next();
    s.recovery.hold = next();
    s.prev_gyr = if count() % 2 == 0 { None } else { Some(Vector3::new(next(), next(), next())) };
    let qq = Quaternion::new(T::lit(q[0]), T::lit(q[1]), T::lit(q[2]), T::lit(q[3]));
    s.frame = UnitQuaternion::new_unchecked(qq);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn stage_never_panics(p in params(), inputs in prop::collection::vec(input(), 1..160)) {
        run(&mut Saturation::<f64>::new(p), &inputs)?;
        run(&mut Saturation::<f32>::new(convert(&p)), &inputs)?;
    }

    #[test]
    fn arbitrary_resumed_state(
        p in params(),
        warm in prop::collection::vec(input(), 0..40),
        v in prop::collection::vec(value(), 1..64),
        n in prop::collection::vec(any::<u16>(), 1..16),
        q in [value(), value(), value(), value()],
        inputs in prop::collection::vec(input(), 1..80),
    ) {
        let mut st = Saturation::<f64>::new(p);
        run(&mut st, &warm)?;
        let mut s = st.state();
        scramble(&mut s, &v, &n, q);
        st.set_state(s);
        run(&mut st, &inputs)?;
        let mut st32 = Saturation::<f32>::new(convert(&p));
        let mut s32 = st32.state();
        scramble(&mut s32, &v, &n, q);
        st32.set_state(s32);
        run(&mut st32, &inputs)?;
    }

    #[test]
    fn offline_never_panics(p in params(), inputs in prop::collection::vec(input(), 0..300), dt in dt()) {
        let s: Vec<Sample<f64>> = inputs.iter().map(sample::<f64>).collect();
        let mut out = vec![Vector3::zeros(); s.len()];
        let mut flags = vec![0u8; s.len()];
        let r = bridge_offline(&p, &s, dt, &mut OfflineBridgeScratch { flags: &mut flags }, &mut out);
        prop_assert_eq!(r.n, s.len());
        if dt.is_finite() && dt > 0.0 {
            for (o, x) in out.iter().zip(&s) {
                if x.gyr.iter().all(|v| v.is_finite()) {
                    prop_assert!(o.iter().all(|v| v.is_finite()), "{:?} -> {:?}", x.gyr, o);
                }
            }
        }
        let s32: Vec<Sample<f32>> = inputs.iter().map(sample::<f32>).collect();
        let mut out32 = vec![Vector3::zeros(); s32.len()];
        bridge_offline(&convert::<f32>(&p), &s32, dt as f32, &mut OfflineBridgeScratch { flags: &mut flags }, &mut out32);
    }
}
