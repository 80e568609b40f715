//! `set_state` on arbitrary states, for every filter and stage: any f32/f64 value in every
//! float field (NaN, ±inf, huge, tiny, any bit pattern), any value in every integer field.
//! It never panics; a refused state leaves the object unchanged; after it the object keeps
//! running on arbitrary samples without panicking, and a filter's orientation stays a
//! finite unit quaternion.
//!
//! In the crate (not `tests/`) because the states are opaque outside it.

use crate::compensation::leak::{LeakState, Moments, LEAK_BLOCKS};
use crate::compensation::{
    CompensationMode, CompensationParams, CompensationStage, CompensatorState, LeakParams, StageState, StartLeak,
};
use crate::diagnostics::Diagnostics;
use crate::filter::{Init, OrientationFilter};
use crate::filters::adaptive::bias::Bias;
use crate::filters::adaptive::magdist::MagDist;
use crate::filters::kalman::motion_noise::FieldRef;
use crate::filters::{
    Adaptive, AdaptiveState, GiState, GyroIntegration, Kalman, KalmanState, Madgwick, MadgwickState, Mahony,
    MahonyState,
};
use crate::lowpass::{Lowpass1, Lowpass3};
use crate::motion::{Accumulator, Category, ClassifierParams, OnlineParams, WindowClassifier, WindowState};
use crate::pipeline::{AnyState, FilterKind, Pipeline, PipelineConfig, PipelineState};
use crate::quat::RotTerms;
use crate::rest::{RestDetector, RestParams, RestState};
use crate::sample::Sample;
use crate::suit::madgwick::{set_rot, MadgwickSuitState};
use crate::suit::mahony::MahonySuitState;
use crate::suit::{Counters, SuitSample};
use crate::{MadgwickSuit, MahonySuit, Real};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::vec::Vec;

/// Any value, weighted towards the ones that break arithmetic.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => -2.0f64..2.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(1e300),
        1 => Just(-1e-300),
        1 => Just(3.4e38),
        2 => any::<f64>(),
    ]
}

/// A pool of arbitrary values the state builders draw from, in order.
#[derive(Clone, Debug)]
struct Pool {
    f: Vec<f64>,
    u: Vec<u32>,
    i: usize,
    j: usize,
}

fn pool() -> impl Strategy<Value = Pool> {
    (proptest::collection::vec(wild(), 600), proptest::collection::vec(any::<u32>(), 120)).prop_map(|(f, u)| Pool {
        f,
        u,
        i: 0,
        j: 0,
    })
}

impl Pool {
    fn t<T: Real>(&mut self) -> T {
        let v = self.f[self.i % self.f.len()];
        self.i += 1;
        T::lit(v)
    }
    fn u(&mut self) -> u32 {
        let v = self.u[self.j % self.u.len()];
        self.j += 1;
        v
    }
    fn b(&mut self) -> bool {
        self.u() & 1 == 0
    }
    fn v3<T: Real>(&mut self) -> Vector3<T> {
        Vector3::new(self.t(), self.t(), self.t())
    }
    fn q<T: Real>(&mut self) -> UnitQuaternion<T> {
        UnitQuaternion::new_unchecked(Quaternion::new(self.t(), self.t(), self.t(), self.t()))
    }
    fn opt_v3<T: Real>(&mut self) -> Option<Vector3<T>> {
        if self.b() {
            Some(self.v3())
        } else {
            None
        }
    }
    fn diag(&mut self) -> Diagnostics {
        Diagnostics { updates: self.u(), skipped: self.u(), gyro_only: self.u(), mag_degraded: self.u() }
    }
    fn lp3<T: Real>(&mut self) -> Lowpass3<T> {
        Lowpass3 { y: self.v3(), v: self.v3(), started: self.b() }
    }
    fn lp1<T: Real>(&mut self) -> Lowpass1<T> {
        Lowpass1 { y: self.t(), started: self.b() }
    }
    fn category(&mut self) -> Option<Category> {
        let k = (self.u() % 7) as usize;
        Category::ALL.get(k).copied()
    }
    fn acc<T: Real>(&mut self) -> Accumulator<T> {
        Accumulator {
            max_abs: self.v3(),
            sum_abs: self.v3(),
            m2: [self.t(), self.t(), self.t(), self.t(), self.t(), self.t()],
            n: self.u(),
        }
    }
    fn rest<T: Real>(&mut self) -> RestState<T> {
        RestState {
            gyr_lp: self.lp3(),
            run_gyr: self.v3(),
            run_acc: self.v3(),
            run_n: self.u(),
            run_acc_n: self.u(),
            run_s: self.t(),
            at_rest: self.b(),
            bias: self.opt_v3(),
            phases: self.u(),
            rest_samples: self.u(),
            skipped: self.u(),
            lp_dt: self.t(),
        }
    }
    fn window<T: Real>(&mut self) -> WindowState<T> {
        let mut blocks = [Accumulator::default(); 8];
        for b in &mut blocks {
            *b = self.acc();
        }
        WindowState {
            blocks,
            // Any u8, with the ring's edge cases common.
            filled: (self.u() % 12) as u8 * if self.b() { 1 } else { 23 },
            head: (self.u() % 12) as u8 * if self.b() { 1 } else { 23 },
            current: self.acc(),
            current_s: self.t(),
            category: self.category(),
            switches: self.u(),
        }
    }
    fn gi<T: Real>(&mut self) -> GiState<T> {
        GiState { q: self.q(), started: self.b(), diag: self.diag() }
    }
    fn madgwick<T: Real>(&mut self) -> MadgwickState<T> {
        let q = self.q();
        // The carried rotation terms: those of q (as a filter makes them) or anything.
        let rot = if self.b() { RotTerms::of(q.quaternion()) } else { self.rot() };
        MadgwickState { q, started: self.b(), diag: self.diag(), rot }
    }
    fn rot<T: Real>(&mut self) -> RotTerms<T> {
        RotTerms { s: self.a3(), p: self.a3(), q: self.a3() }
    }
    fn a3<T: Real>(&mut self) -> [T; 3] {
        [self.t(), self.t(), self.t()]
    }
    fn sq<T: Real, const N: usize>(&mut self) -> [[T; N]; 4] {
        core::array::from_fn(|_| core::array::from_fn(|_| self.t()))
    }
    fn counters<const N: usize>(&mut self) -> Counters<N> {
        let mut c = || core::array::from_fn(|_| self.u());
        Counters { updates: c(), skipped: c(), gyro_only: c(), mag_degraded: c() }
    }
    // Structure of arrays: indexed by sensor on purpose.
    #[allow(clippy::needless_range_loop)]
    fn madgwick_suit<T: Real, const N: usize>(&mut self) -> MadgwickSuitState<T, N> {
        let q = self.sq();
        let mut rot = [[[T::zero(); N]; 3]; 3];
        for i in 0..N {
            let r =
                if self.b() { RotTerms::of(&Quaternion::new(q[0][i], q[1][i], q[2][i], q[3][i])) } else { self.rot() };
            set_rot(&mut rot, i, &r);
        }
        MadgwickSuitState { q, awaiting: core::array::from_fn(|_| self.b()), diag: self.counters(), rot }
    }
    fn mahony_suit<T: Real, const N: usize>(&mut self) -> MahonySuitState<T, N> {
        let q = self.sq();
        let e_int = core::array::from_fn(|_| core::array::from_fn(|_| self.t()));
        MahonySuitState { q, e_int, awaiting: core::array::from_fn(|_| self.b()), diag: self.counters() }
    }
    fn mahony<T: Real>(&mut self) -> MahonyState<T> {
        MahonyState { q: self.q(), started: self.b(), e_int: self.v3(), diag: self.diag() }
    }
    fn kalman<T: Real>(&mut self) -> KalmanState<T> {
        let mut p = [T::zero(); 6];
        for v in &mut p {
            *v = self.t();
        }
        let field = if self.b() { Some(FieldRef { norm: self.t(), dip: self.t() }) } else { None };
        KalmanState { q: self.q(), w: self.v3(), rate_var: self.t(), p, field, diag: self.diag(), coeff_dt: self.t() }
    }
    fn adaptive<T: Real>(&mut self) -> AdaptiveState<T> {
        let reference = if self.b() { Some((self.t(), self.t())) } else { None };
        AdaptiveState {
            q: self.q(),
            started: self.b(),
            q_gyr: self.q(),
            q_acc: self.q(),
            delta: self.t(),
            q_delta: self.q(),
            acc_lp: self.lp3(),
            acc_init: (self.u(), self.t()),
            mag_init_k: self.t(),
            bias: Bias { b: self.v3(), p: [self.t(), self.t(), self.t(), self.t(), self.t(), self.t()] },
            r_lp: [self.lp3(), self.lp3()],
            rb_lp: self.lp3(),
            rz_lp: (self.v3(), self.t(), self.b()),
            rest: self.rest(),
            mag: MagDist {
                norm: self.lp1(),
                dip: self.lp1(),
                reference,
                candidate: (self.t(), self.t(), self.t()),
                candidate_motion: self.t(),
                disturbed_t: self.t(),
                undisturbed_t: self.t(),
                disturbed: self.b(),
            },
            mag_cal: crate::filters::adaptive::magcal::MagCal {
                origin: if self.b() { Some(self.v3()) } else { None },
                pp: core::array::from_fn(|_| self.t()),
                py: core::array::from_fn(|_| self.t()),
                yy: self.t(),
                n: self.t(),
                since: self.t(),
                gap: self.t(),
                in_use: crate::filters::adaptive::magcal::Correction {
                    offset: self.v3(),
                    soft: if self.b() { Some(nalgebra::Matrix3::from_fn(|_, _| self.t())) } else { None },
                    radius: self.t(),
                },
            },
            window: self.window(),
            mag_factor: self.t(),
            acc_rejected: self.u(),
            coeff_dt: self.t(),
            sat: self.saturation(),
            rec_seeded: self.b(),
            rec_avg: (self.u(), self.t()),
            acc_clip_frac: self.t(),
            check: if self.b() { Some(self.q()) } else { None },
            prefer_bridged: self.b(),
            prev_quasi_static: self.b(),
            bridge_switches: self.u(),
            diag: self.diag(),
        }
    }
    fn saturation<T: Real>(&mut self) -> crate::saturation::SaturationState<T> {
        let mut s = crate::saturation::SaturationState::default();
        let v: Vec<f64> = (0..48).map(|_| self.t::<f64>()).collect();
        let n: Vec<u16> = (0..24).map(|_| self.u() as u16).collect();
        crate::saturation::proptest::scramble(&mut s, &v, &n, [self.t(), self.t(), self.t(), self.t()]);
        s
    }
    fn moments<T: Real>(&mut self) -> Moments<T> {
        Moments { sum: self.v3(), sum2: self.v3(), t: self.t() }
    }
    fn leak<T: Real>(&mut self) -> LeakState<T> {
        let mut blocks = [Moments::default(); LEAK_BLOCKS];
        for b in &mut blocks {
            *b = self.moments();
        }
        // Any u8, with the edge cases of the ring and the axis masks common.
        let mut byte = || (self.u() % 12) as u8 * if self.u() & 1 == 0 { 1 } else { 23 };
        let (filled, head, open, left) = (byte(), byte(), byte(), byte());
        LeakState {
            q: self.q(),
            blocks,
            filled,
            reference: self.opt_v3(),
            swing0: self.v3(),
            head,
            current: self.moments(),
            integral: self.v3(),
            d: self.v3(),
            open,
            left,
            held: [(self.u() % 300) as u8, self.u() as u8, (self.u() % 10) as u8],
            active: self.b(),
            stretches: self.u(),
            skipped: self.u(),
        }
    }
    fn stage<T: Real>(&mut self) -> StageState<T> {
        StageState {
            comp: CompensatorState { d: self.v3(), skipped: self.u() },
            leak: self.leak(),
            rest: self.rest(),
            window: self.window(),
            take: self.acc(),
            take_s: self.t(),
            category: self.category(),
            switches: self.u(),
            b: self.v3(),
        }
    }
    fn any<T: Real>(&mut self, kind: FilterKind) -> AnyState<T> {
        match kind {
            FilterKind::Gi => AnyState::Gi(self.gi()),
            FilterKind::Madgwick => AnyState::Madgwick(self.madgwick()),
            FilterKind::Mahony => AnyState::Mahony(self.mahony()),
            FilterKind::Kalman => AnyState::Kalman(self.kalman()),
            FilterKind::Adaptive => AnyState::Adaptive(self.adaptive()),
        }
    }
}

/// A sample and a step, anything goes (the usual values common).
fn input() -> impl Strategy<Value = (Sample<f64>, f64)> {
    let v = || prop_oneof![4 => [-20.0f64..20.0, -20.0f64..20.0, -20.0f64..20.0], 1 => [wild(), wild(), wild()]];
    let dt = prop_oneof![4 => 1e-4f64..0.05, 1 => wild()];
    (v(), v(), proptest::option::of(v()), dt).prop_map(|(g, a, m, dt)| {
        (Sample { gyr: Vector3::from(g), acc: Vector3::from(a), mag: m.map(Vector3::from) }, dt)
    })
}

fn cast<T: Real>(s: &Sample<f64>) -> Sample<T> {
    let c = |v: &Vector3<f64>| v.map(T::lit);
    Sample { gyr: c(&s.gyr), acc: c(&s.acc), mag: s.mag.as_ref().map(c) }
}

fn unit_finite<T: Real>(q: &UnitQuaternion<T>) -> bool {
    let c = q.coords;
    c.iter().all(|v| v.finite()) && (c.norm() - T::one()).abs() < T::lit(1e-3)
}

/// Sets `state` (arbitrary) on a filter that has already run a little, then runs it.
fn check_filter<T: Real, F: OrientationFilter<T> + Copy>(
    mut f: F,
    state: F::State,
    inputs: &[(Sample<f64>, f64)],
) -> Result<(), TestCaseError>
where
    F::State: PartialEq + core::fmt::Debug,
{
    for (s, dt) in inputs.iter().take(3) {
        f.update(&cast(s), T::lit(*dt));
    }
    let before = f.state();
    match f.set_state(state) {
        Ok(()) => {}
        Err(_) => prop_assert_eq!(f.state(), before, "a refused state leaves the filter unchanged"),
    }
    prop_assert!(unit_finite(&f.quaternion()), "after set_state: {:?}", f.quaternion());
    for (s, dt) in inputs {
        f.update(&cast(s), T::lit(*dt));
        prop_assert!(unit_finite(&f.quaternion()), "{:?}", f.quaternion());
    }
    // Whatever it holds now, reading and setting it again does not panic.
    let _ = f.set_state(f.state());
    Ok(())
}

/// A state the filter itself produced, from any input, is always accepted (resume never
/// fails on a genuine state), and resuming from it continues bit for bit.
fn check_genuine<T: Real, F: OrientationFilter<T> + Copy>(
    mut f: F,
    inputs: &[(Sample<f64>, f64)],
) -> Result<(), TestCaseError>
where
    F::State: PartialEq + core::fmt::Debug,
{
    let mut g = f;
    let half = inputs.len() / 2;
    for (s, dt) in &inputs[..half] {
        f.update(&cast(s), T::lit(*dt));
    }
    let st = f.state();
    prop_assert!(g.set_state(st).is_ok(), "{} refused its own state {:?}", std::any::type_name::<F>(), st);
    for (s, dt) in &inputs[half..] {
        f.update(&cast(s), T::lit(*dt));
        g.update(&cast(s), T::lit(*dt));
    }
    prop_assert_eq!(f.state(), g.state());
    let st = f.state();
    prop_assert!(f.set_state(st).is_ok(), "{} refused its own state {:?}", std::any::type_name::<F>(), st);
    Ok(())
}

/// The suit sample of step `k`: sensor i gets input k + i (so the sensors differ).
fn suit_sample<T: Real, const N: usize>(inputs: &[(Sample<f64>, f64)], k: usize) -> (SuitSample<T, N>, T) {
    let samples: [Sample<T>; N] = core::array::from_fn(|i| cast(&inputs[(k + i) % inputs.len()].0));
    (SuitSample::from_samples(&samples), T::lit(inputs[k].1))
}

fn suit_unit_finite<T: Real, const N: usize>(q: &[UnitQuaternion<T>; N]) -> bool {
    q.iter().all(unit_finite)
}

/// The suits as [`check_filter`] and [`check_genuine`] do the single filters: an arbitrary
/// state never panics, a refused one leaves the suit unchanged, the orientations stay finite
/// unit quaternions; a genuine state is accepted and resumes bit for bit.
fn check_suits<T: Real>(p: &mut Pool, inputs: &[(Sample<f64>, f64)], init: Init<T>) -> Result<(), TestCaseError> {
    const N: usize = 4;
    macro_rules! check {
        ($suit:expr, $state:expr) => {{
            let mut f = $suit;
            for k in 0..inputs.len().min(3) {
                let (x, dt) = suit_sample::<T, N>(inputs, k);
                f.update(&x, dt);
            }
            let mut g = f;
            let before = f.state();
            if f.set_state($state).is_err() {
                prop_assert_eq!(f.state(), before, "a refused state leaves the suit unchanged");
            }
            prop_assert!(suit_unit_finite(&f.quaternions()), "after set_state: {:?}", f.quaternions());
            for k in 0..inputs.len() {
                let (x, dt) = suit_sample::<T, N>(inputs, k);
                f.update(&x, dt);
                prop_assert!(suit_unit_finite(&f.quaternions()), "{:?}", f.quaternions());
            }
            let _ = f.set_state(f.state());
            // Genuine: g's own state resumes bit for bit.
            let mut h = g;
            prop_assert!(h.set_state(g.state()).is_ok());
            for k in 0..inputs.len() {
                let (x, dt) = suit_sample::<T, N>(inputs, k);
                g.update(&x, dt);
                h.update(&x, dt);
            }
            prop_assert_eq!(g.state(), h.state());
            prop_assert!(h.set_state(g.state()).is_ok());
        }};
    }
    check!(MadgwickSuit::<T, N>::new(Default::default(), init), p.madgwick_suit::<T, N>());
    check!(MahonySuit::<T, N>::new(Default::default(), init), p.mahony_suit::<T, N>());
    Ok(())
}

fn modes() -> [CompensationMode<f64>; 6] {
    [
        CompensationMode::None,
        CompensationMode::Fixed(0.0135),
        CompensationMode::Category(Category::L1),
        CompensationMode::Auto,
        CompensationMode::Online,
        CompensationMode::Rest,
    ]
}

fn mode32(m: CompensationMode<f64>) -> CompensationMode<f32> {
    match m {
        CompensationMode::None => CompensationMode::None,
        CompensationMode::Fixed(b) => CompensationMode::Fixed(b as f32),
        CompensationMode::Category(c) => CompensationMode::Category(c),
        CompensationMode::Auto => CompensationMode::Auto,
        CompensationMode::Online => CompensationMode::Online,
        CompensationMode::Rest => CompensationMode::Rest,
    }
}

fn check_all_filters<T: Real>(p: &mut Pool, inputs: &[(Sample<f64>, f64)]) -> Result<(), TestCaseError> {
    let init = if p.b() { Init::Fqa } else { Init::Identity };
    check_filter::<T, _>(GyroIntegration::new(Default::default(), init), p.gi(), inputs)?;
    check_filter::<T, _>(Madgwick::new(Default::default(), init), p.madgwick(), inputs)?;
    check_filter::<T, _>(Mahony::new(Default::default(), init), p.mahony(), inputs)?;
    check_filter::<T, _>(Kalman::new(Default::default(), init), p.kalman(), inputs)?;
    check_filter::<T, _>(Adaptive::new(Default::default(), init), p.adaptive(), inputs)?;
    // The adaptive filter with every optional mechanism on, so the state's window and
    // rejection fields are used.
    let all = crate::AdaptiveParams { motion_gains: true, acc_rejection: true, ..Default::default() };
    check_filter::<T, _>(Adaptive::new(all, init), p.adaptive(), inputs)?;
    check_suits::<T>(p, inputs, init)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    #[test]
    fn filters_survive_arbitrary_states(mut p in pool(), inputs in proptest::collection::vec(input(), 1..30)) {
        check_all_filters::<f64>(&mut p, &inputs)?;
        check_all_filters::<f32>(&mut p, &inputs)?;
    }

    #[test]
    fn genuine_states_are_always_accepted(inputs in proptest::collection::vec(input(), 2..60), fqa in any::<bool>()) {
        let init = if fqa { Init::Fqa } else { Init::Identity };
        check_genuine::<f64, _>(GyroIntegration::new(Default::default(), init), &inputs)?;
        check_genuine::<f64, _>(Madgwick::new(Default::default(), init), &inputs)?;
        check_genuine::<f64, _>(Mahony::new(Default::default(), init), &inputs)?;
        check_genuine::<f64, _>(Kalman::new(Default::default(), init), &inputs)?;
        check_genuine::<f64, _>(Adaptive::new(Default::default(), init), &inputs)?;
        let all = crate::AdaptiveParams { motion_gains: true, acc_rejection: true, ..Default::default() };
        check_genuine::<f64, _>(Adaptive::new(all, init), &inputs)?;
        let init32 = if fqa { Init::Fqa } else { Init::Identity };
        check_genuine::<f32, _>(Adaptive::<f32>::new(Default::default(), init32), &inputs)?;
        for m in modes() {
            for kind in FilterKind::ALL {
                let mut a = Pipeline::new(PipelineConfig::new(kind, m));
                let mut b = a;
                let half = inputs.len() / 2;
                for (s, dt) in &inputs[..half] {
                    a.update(s, *dt);
                }
                prop_assert!(b.set_state(a.state()).is_ok(), "{kind} {}", m.name());
                for (s, dt) in &inputs[half..] {
                    a.update(s, *dt);
                    b.update(s, *dt);
                }
                prop_assert_eq!(a.state(), b.state());
            }
        }
    }

    #[test]
    fn pipeline_survives_arbitrary_states(
        mut p in pool(),
        k in 0usize..5,
        other in 0usize..5,
        m in 0usize..6,
        inputs in proptest::collection::vec(input(), 1..30),
    ) {
        let kind = FilterKind::ALL[k];
        let cfg = PipelineConfig::new(kind, modes()[m]);
        let mut a = Pipeline::new(cfg);
        for (s, dt) in inputs.iter().take(3) {
            a.update(s, *dt);
        }
        let before = a.state();
        // Either kind of filter state: another kind must be refused.
        let st = PipelineState { stage: p.stage(), filter: p.any(FilterKind::ALL[other]) };
        match a.set_state(st) {
            Ok(()) => prop_assert_eq!(other, k, "a state of another filter kind was accepted"),
            Err(_) => prop_assert_eq!(a.state(), before),
        }
        for (s, dt) in &inputs {
            a.update(s, *dt);
            prop_assert!(unit_finite(&a.quaternion()));
            let d = a.diagnostics();
            prop_assert!(d.b.iter().all(|v| v.is_finite()) && d.correction.iter().all(|v| v.is_finite()));
        }
        // f32 too.
        let mut a = Pipeline::<f32>::new(PipelineConfig::new(kind, mode32(modes()[m])));
        let _ = a.set_state(PipelineState { stage: p.stage(), filter: p.any(FilterKind::ALL[other]) });
        for (s, dt) in &inputs {
            a.update(&cast(s), *dt as f32);
            prop_assert!(unit_finite(&a.quaternion()));
        }
    }

    #[test]
    fn stage_window_and_rest_survive_arbitrary_states(
        mut p in pool(),
        m in 0usize..6,
        inputs in proptest::collection::vec(input(), 1..40),
    ) {
        let mut st = CompensationStage::new(
            modes()[m],
            CompensationParams::default(),
            RestParams::default(),
            ClassifierParams::default(),
        );
        let before = st.state();
        if st.set_state(p.stage()).is_err() {
            prop_assert_eq!(st.state(), before);
        }
        for (s, dt) in &inputs {
            st.process(s, *dt);
            let d = st.diagnostics();
            prop_assert!(d.b.iter().all(|v| v.is_finite()) && d.correction.iter().all(|v| v.is_finite()));
            prop_assert!(d.bias.is_none_or(|b| b.iter().all(|v| v.is_finite())));
        }

        let mut w = WindowClassifier::<f64>::new(ClassifierParams::default(), OnlineParams::default());
        let ws = p.window();
        let valid = (ws.head as usize) < 8 && (ws.filled as usize) <= 8;
        let before = w.state();
        match w.set_state(ws) {
            Ok(()) => prop_assert!(valid, "an out-of-range ring index was accepted"),
            Err(_) => prop_assert_eq!(w.state(), before),
        }
        for (s, dt) in &inputs {
            w.update(&s.gyr, *dt);
            let _ = w.stats();
        }

        // The leak alone, with a short window so blocks close within the inputs.
        let params = LeakParams { window_s: 0.2, ..LeakParams::default() };
        let mut l = StartLeak::<f64>::new(params);
        let ls = p.leak();
        let before = l.state();
        if l.set_state(ls).is_err() {
            prop_assert_eq!(l.state(), before);
        } else {
            prop_assert!((ls.head as usize) < LEAK_BLOCKS && (ls.filled as usize) <= LEAK_BLOCKS);
        }
        for (i, (s, dt)) in inputs.iter().enumerate() {
            let out = l.update(&s.gyr, *dt, i % 7 == 6);
            prop_assert!(l.correction().iter().all(|v| v.is_finite()));
            prop_assert!(!s.gyr.iter().all(|v| v.is_finite()) || out.iter().all(|v| v.is_finite()));
        }
        let mut l32 = StartLeak::<f32>::new(LeakParams { window_s: 0.2, ..LeakParams::default() });
        let _ = l32.set_state(p.leak());
        for (s, dt) in &inputs {
            l32.update(&s.gyr.map(|v| v as f32), *dt as f32, false);
            prop_assert!(l32.correction().iter().all(|v| v.is_finite()));
        }

        let mut r = RestDetector::<f64>::new(RestParams::default());
        let before = r.state();
        if r.set_state(p.rest()).is_err() {
            prop_assert_eq!(r.state(), before);
        }
        for (s, dt) in &inputs {
            r.update(s, *dt);
            prop_assert!(r.bias().is_none_or(|b| b.iter().all(|v| v.is_finite())));
            prop_assert!(r.lowpass_gyr().iter().all(|v| v.is_finite()) || !r.at_rest());
        }
    }
}

#[test]
fn ring_index_past_the_window_is_refused_not_a_panic() {
    // The reported defect: `head >= 8` indexed `blocks[head]`, and `filled + 1` overflowed.
    let mut w = WindowClassifier::<f64>::new(ClassifierParams::default(), OnlineParams::default());
    let bad = WindowState { head: 8, filled: 255, ..WindowState::default() };
    assert!(w.set_state(bad).is_err());
    let bad = WindowState { head: 200, ..WindowState::default() };
    assert!(w.set_state(bad).is_err());
    let edge = WindowState { head: 7, filled: 8, ..WindowState::default() };
    assert!(w.set_state(edge).is_ok());
    for i in 0..2000 {
        w.update(&Vector3::new((i as f64 * 0.01).sin(), 0.0, 0.2), 0.01);
    }
    assert!(w.category().is_some());
}
