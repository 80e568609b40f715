//! The pipeline: parity with the bare filters in mode none, resume, batch vs streaming,
//! names, state sizes.

use drift_core::advanced::{survey, AnyFilter, OfflineScratch, PipelineState, Prior, StateError};
use drift_core::{
    run, Adaptive, Category, CompensationMode, Dt, FilterKind, FilterParams, GiParams, GyroIntegration, Init,
    Integrator, Kalman, Madgwick, Mahony, OrientationFilter, Pipeline, PipelineConfig, Preset, RunError, RunReport,
    Sample,
};
use nalgebra::{UnitQuaternion, Vector3};

const DT: f64 = 0.01;

/// 3 s rest then 7 s of rotation, with a gyro offset and a magnetometer.
fn take() -> Vec<Sample<f64>> {
    (0..1000)
        .map(|i| {
            let t = i as f64 * DT;
            let off = Vector3::new(0.01, -0.005, 0.002);
            let w = if t < 3.0 { Vector3::zeros() } else { Vector3::new((2.0 * t).sin(), 0.5 * (3.0 * t).cos(), 0.3) };
            let jitter = ((i * 7919) % 13) as f64 * 1e-4;
            Sample::marg(
                (w + off).map(|x| x + jitter).into(),
                [0.3 * (t).sin(), 0.2, 9.81 + jitter],
                [20.0, 5.0 + jitter, -40.0],
            )
        })
        .collect()
}

fn bare<F: OrientationFilter<f64>>(mut f: F, s: &[Sample<f64>]) -> Vec<UnitQuaternion<f64>> {
    s.iter()
        .map(|x| {
            f.update(x, DT);
            f.quaternion()
        })
        .collect()
}

fn piped(cfg: PipelineConfig<f64>, s: &[Sample<f64>]) -> Vec<UnitQuaternion<f64>> {
    let mut p = Pipeline::new(cfg);
    s.iter()
        .map(|x| {
            p.update(x, DT);
            p.quaternion()
        })
        .collect()
}

#[test]
fn mode_none_is_the_bare_filter_bit_for_bit() {
    let s = take();
    for init in [Init::Fqa, Init::Identity] {
        let c = |kind| FilterParams::<f64>::preset(kind, Preset::Medium);
        let cfg = |kind| PipelineConfig { filter: c(kind), init, ..Default::default() };
        let p = |kind| match c(kind) {
            FilterParams::Gi(p) => bare(GyroIntegration::new(p, init), &s),
            FilterParams::Madgwick(p) => bare(Madgwick::new(p, init), &s),
            FilterParams::Mahony(p) => bare(Mahony::new(p, init), &s),
            FilterParams::Kalman(p) => bare(Kalman::new(p, init), &s),
            FilterParams::Adaptive(p) => bare(Adaptive::new(p, init), &s),
        };
        for kind in FilterKind::ALL {
            assert_eq!(c(kind).kind(), kind);
            assert_eq!(piped(cfg(kind), &s), p(kind), "{kind}");
            assert_eq!(piped(cfg(kind), &s), bare(AnyFilter::new(cfg(kind).filter, init), &s), "{kind}");
        }
    }
}

/// `run` online, one row per sample.
fn run_online(
    cfg: &PipelineConfig<f64>,
    s: &[Sample<f64>],
    dt: Dt<'_, f64>,
    out: &mut [UnitQuaternion<f64>],
) -> RunReport<f64> {
    run(cfg, s, dt, None, out).expect("online runs never fail")
}

fn all_modes() -> [CompensationMode<f64>; 6] {
    [
        CompensationMode::None,
        CompensationMode::fixed_default(),
        CompensationMode::Category(Category::M1),
        CompensationMode::Auto,
        CompensationMode::Online,
        CompensationMode::Rest,
    ]
}

#[test]
fn resume_equals_straight_run() {
    let s = take();
    for kind in FilterKind::ALL {
        for mode in all_modes() {
            let cfg = PipelineConfig::new(kind, mode);
            let straight = piped(cfg, &s);
            let mut a = Pipeline::new(cfg);
            let mut out = Vec::new();
            for x in &s[..500] {
                a.update(x, DT);
                out.push(a.quaternion());
            }
            let saved: PipelineState<f64> = a.state();
            let mut b = Pipeline::new(cfg);
            b.set_state(saved).unwrap();
            for x in &s[500..] {
                b.update(x, DT);
                out.push(b.quaternion());
            }
            assert_eq!(out, straight, "{kind} {}", mode.name());
            // reset() starts over.
            a.reset();
            assert_eq!(piped(cfg, &s[..10]), {
                let mut v = Vec::new();
                for x in &s[..10] {
                    a.update(x, DT);
                    v.push(a.quaternion());
                }
                v
            });
        }
    }
}

#[test]
fn batch_equals_streaming() {
    let s = take();
    let dts = vec![DT; s.len()];
    for kind in FilterKind::ALL {
        for mode in all_modes() {
            let cfg = PipelineConfig::new(kind, mode);
            let mut a = vec![UnitQuaternion::identity(); s.len()];
            let mut b = a.clone();
            let ra = run_online(&cfg, &s, Dt::Fixed(DT), &mut a);
            let rb = run_online(&cfg, &s, Dt::PerSample(&dts), &mut b);
            assert_eq!(a, b);
            assert_eq!(ra, rb);
            assert_eq!(ra.n, s.len());
            // Streaming with the first pass's prior gives the same; without a first pass
            // (modes other than auto and rest) it is the plain streaming pipeline.
            let prior = match mode {
                CompensationMode::Auto | CompensationMode::Rest => {
                    survey(&s, Dt::Fixed(DT), &cfg.classifier, &cfg.rest).prior()
                }
                _ => Prior::default(),
            };
            let mut p = Pipeline::with_prior(cfg, prior);
            let streamed: Vec<_> = s
                .iter()
                .map(|x| {
                    p.update(x, DT);
                    p.quaternion()
                })
                .collect();
            assert_eq!(a, streamed, "{kind} {}", mode.name());
        }
    }
}

#[test]
fn auto_report() {
    let s = take();
    let cfg = PipelineConfig::new(FilterKind::Gi, CompensationMode::Auto);
    let mut out = vec![UnitQuaternion::identity(); s.len()];
    let r = run_online(&cfg, &s, Dt::Fixed(DT), &mut out);
    let sv = r.survey.expect("auto runs a first pass");
    assert_eq!(r.category(), Some(sv.stats.category));
    assert!(r.rest_found());
    let bias = sv.first_rest_bias.unwrap();
    assert!((bias - Vector3::new(0.01, -0.005, 0.002)).abs().max() < 1e-3, "{bias:?}");
    assert!(r.diagnostics.bias.is_some());
}

#[test]
fn shortest_slice_wins() {
    let s = take();
    let mut out = vec![UnitQuaternion::identity(); 100];
    let r = run_online(&PipelineConfig::default(), &s, Dt::Fixed(DT), &mut out);
    assert_eq!(r.n, 100);
    let dts = [DT; 40];
    let r = run_online(&PipelineConfig::default(), &s, Dt::PerSample(&dts), &mut out);
    assert_eq!(r.n, 40);
    let r = run_online(&PipelineConfig::<f64>::default(), &[], Dt::Fixed(DT), &mut out);
    assert_eq!((r.n, r.start), (0, None));
}

#[test]
fn varying_dt_is_used() {
    // The same motion sampled unevenly: exact GI with per-sample dt integrates the angle.
    let w = 0.5;
    let dts: Vec<f64> = (0..400).map(|i| if i % 2 == 0 { 0.005 } else { 0.015 }).collect();
    let s: Vec<_> = dts.iter().map(|_| Sample::imu([0.0, 0.0, w], [0.0, 0.0, 9.81])).collect();
    let cfg = PipelineConfig {
        init: Init::Identity,
        filter: FilterParams::Gi(GiParams { integrator: Integrator::Exact }),
        ..PipelineConfig::default()
    };
    let mut out = vec![UnitQuaternion::identity(); s.len()];
    run_online(&cfg, &s, Dt::PerSample(&dts), &mut out);
    let t: f64 = dts.iter().sum();
    assert!((out.last().unwrap().angle() - w * t).abs() < 1e-9);
}

#[test]
fn names_parse() {
    for k in FilterKind::ALL {
        assert_eq!(FilterKind::parse(k.name()), Some(k));
        assert_eq!(FilterKind::parse(&k.name().to_uppercase()), Some(k));
    }
    assert_eq!(FilterKind::parse("gi"), Some(FilterKind::Gi));
    assert_eq!(FilterKind::parse("nope"), None);
    let FilterParams::Madgwick(m) = FilterParams::<f32>::preset(FilterKind::Madgwick, Preset::Strong) else {
        panic!("Madgwick")
    };
    assert_eq!(m.beta, 0.4);
    let FilterParams::Mahony(m) = FilterParams::<f32>::preset(FilterKind::Mahony, Preset::Strong) else {
        panic!("Mahony")
    };
    assert_eq!(m.kp, 1.0);
    assert_eq!(FilterParams::<f32>::default().kind(), FilterKind::Madgwick);
}

#[test]
fn state_sizes() {
    use core::mem::size_of;
    use drift_core::advanced::{
        CompensatorState, LeakState, MotionClassifier, RestState, StageState, WindowClassifier,
    };
    let sizes = [
        ("CompensatorState<f32>", size_of::<CompensatorState<f32>>()),
        ("LeakState<f32>", size_of::<LeakState<f32>>()),
        ("RestState<f32>", size_of::<RestState<f32>>()),
        ("MotionClassifier<f32>", size_of::<MotionClassifier<f32>>()),
        ("WindowClassifier<f32>", size_of::<WindowClassifier<f32>>()),
        ("StageState<f32>", size_of::<StageState<f32>>()),
        ("Pipeline<f32>", size_of::<Pipeline<f32>>()),
        ("Pipeline<f64>", size_of::<Pipeline<f64>>()),
    ];
    for (n, s) in sizes {
        eprintln!("{n}: {s} bytes");
    }
    assert!(size_of::<CompensatorState<f32>>() <= 16);
    // The one rest detector keeps VQF's two low-pass filters and the run's sum.
    assert!(size_of::<RestState<f32>>() <= 112);
    assert!(size_of::<MotionClassifier<f32>>() <= 80);
    assert!(size_of::<WindowClassifier<f32>>() <= 600);
    // The leak of auto/online: 8 blocks of the rotation vector's moments and the attitude.
    assert!(size_of::<LeakState<f32>>() <= 360);
    // The adaptive filter carries the motion classifier's window (its `motion_gains`), the
    // offset's covariance and filtered regressors, the saturation stage's state,
    // parameters and coefficients and the magnetometer fit's normal equations (the
    // ellipsoid's 9 × 9), the bridge check's second hypothesis; the stage the leak's state
    // and parameters (5136 bytes measured).
    assert!(size_of::<Pipeline<f32>>() <= 5170);
}

#[test]
fn compensate_is_what_the_filter_sees() {
    // GI with the exact integrator over the compensated gyro equals the pipeline.
    let s = take();
    for mode in all_modes() {
        let cfg = PipelineConfig {
            init: Init::Identity,
            filter: FilterParams::Gi(GiParams { integrator: Integrator::Exact }),
            ..PipelineConfig::new(FilterKind::Gi, mode)
        };
        let mut w = vec![Vector3::zeros(); s.len()];
        let r = drift_core::advanced::compensate(&cfg, &s, Dt::Fixed(DT), &mut w);
        assert_eq!(r.n, s.len());
        let corrected: Vec<_> = s.iter().zip(&w).map(|(x, w)| Sample { gyr: *w, ..*x }).collect();
        let plain = PipelineConfig { mode: CompensationMode::None, ..cfg };
        let mut a = vec![UnitQuaternion::identity(); s.len()];
        let mut b = a.clone();
        run_online(&cfg, &s, Dt::Fixed(DT), &mut a);
        run_online(&plain, &corrected, Dt::Fixed(DT), &mut b);
        assert_eq!(a, b, "{}", mode.name());
    }
}

#[test]
fn run_reports_the_first_row_with_an_orientation() {
    // FQA start: rows before the first usable accelerometer have no orientation.
    let mut s = take();
    for x in &mut s[..7] {
        x.acc = Vector3::zeros();
    }
    for kind in FilterKind::ALL {
        let mut out = vec![UnitQuaternion::identity(); s.len()];
        let r = run_online(&PipelineConfig::new(kind, CompensationMode::None), &s, Dt::Fixed(DT), &mut out);
        assert_eq!(r.start, Some(7), "{kind}");
        assert_eq!(r.diagnostics.filter.skipped, 7, "{kind}");
    }
    // A given start has an orientation from the first sample with a usable dt.
    let cfg = PipelineConfig { init: Init::Identity, ..PipelineConfig::default() };
    let dts: Vec<f64> = (0..s.len()).map(|i| if i < 3 { f64::NAN } else { DT }).collect();
    let mut out = vec![UnitQuaternion::identity(); s.len()];
    assert_eq!(run_online(&cfg, &s, Dt::PerSample(&dts), &mut out).start, Some(3));
    // No usable accelerometer at all: never started.
    let none: Vec<_> = s.iter().map(|x| Sample { acc: Vector3::zeros(), ..*x }).collect();
    assert_eq!(run_online(&PipelineConfig::default(), &none, Dt::Fixed(DT), &mut out).start, None);
}

#[test]
fn run_offline_is_the_adaptive_entry_point() {
    let s = take();
    let n = s.len();
    let (mut var, mut bias, mut rest) = (vec![0.0; n], vec![Vector3::zeros(); n], vec![false; n]);
    let mut out = vec![UnitQuaternion::identity(); n];
    let cfg = PipelineConfig::new(FilterKind::Adaptive, CompensationMode::None);
    let mut scratch = OfflineScratch { var: &mut var, bias: &mut bias, rest: &mut rest };
    let r = run(&cfg, &s, Dt::Fixed(DT), Some(&mut scratch), &mut out).unwrap();
    assert_eq!((r.n, r.start), (n, Some(0)));
    assert!(r.rest_found(), "the take opens with 3 s of rest");
    assert_eq!(r.diagnostics.filter.updates as usize, n);
    // The same as the adaptive filter's offline function.
    let FilterParams::Adaptive(p) = cfg.filter else { unreachable!() };
    let mut want = vec![UnitQuaternion::identity(); n];
    let rep = drift_core::advanced::estimate_offline(&p, cfg.init, &s, Dt::Fixed(DT), &mut scratch, &mut want);
    assert_eq!(out, want);
    assert_eq!(rep.rest_phases as u32, r.diagnostics.rest_phases);
    // Typed errors, not panics: another filter, a compensation mode, short scratch.
    let gi = PipelineConfig::new(FilterKind::Gi, CompensationMode::None);
    assert_eq!(
        run(&gi, &s, Dt::Fixed(DT), Some(&mut scratch), &mut out),
        Err(RunError::OfflineUnsupported(FilterKind::Gi))
    );
    let auto = PipelineConfig::new(FilterKind::Adaptive, CompensationMode::Auto);
    assert_eq!(run(&auto, &s, Dt::Fixed(DT), Some(&mut scratch), &mut out), Err(RunError::OfflineWithCompensation));
    let (mut v2, mut b2, mut r2) = (vec![0.0; 10], vec![Vector3::zeros(); n], vec![false; n]);
    let mut short = OfflineScratch { var: &mut v2, bias: &mut b2, rest: &mut r2 };
    assert_eq!(
        run(&cfg, &s, Dt::Fixed(DT), Some(&mut short), &mut out),
        Err(RunError::ScratchTooShort { needed: n, got: 10 })
    );
    assert!(RunError::OfflineWithCompensation.to_string().contains("compensation none"));
}

#[test]
fn set_state_of_another_kind_is_refused() {
    let s = take();
    let mut m = AnyFilter::<f64>::new(FilterParams::new(FilterKind::Madgwick), Init::Fqa);
    let k = AnyFilter::<f64>::new(FilterParams::new(FilterKind::Kalman), Init::Fqa);
    for x in &s[..100] {
        m.update(x, DT);
    }
    let before = m.state();
    assert_eq!(m.set_state(k.state()), Err(StateError::WrongKind));
    assert_eq!(m.state(), before, "left unchanged");
    assert_eq!(m.set_state(before), Ok(()));
    // Through a pipeline: refused as a whole (the stage is not changed either).
    let mut a = Pipeline::new(PipelineConfig::new(FilterKind::Madgwick, CompensationMode::Online));
    let b = Pipeline::new(PipelineConfig::new(FilterKind::Mahony, CompensationMode::Online));
    for x in &s[..300] {
        a.update(x, DT);
    }
    let before = a.state();
    assert_eq!(a.set_state(b.state()), Err(StateError::WrongKind));
    assert_eq!(a.state(), before);
}

/// `run_with_bias`: the same orientations as `run`, the adaptive filter's offset after every
/// sample online (as stepping it by hand gives), the scratch's offsets offline, nothing
/// written for filters without an offset of their own.
#[test]
fn run_with_bias_writes_the_adaptive_offset() {
    use drift_core::advanced::run_with_bias;
    let s = take();
    let n = s.len();
    let cfg = PipelineConfig::<f64>::new(FilterKind::Adaptive, CompensationMode::None);
    let (mut q1, mut q2) = (vec![UnitQuaternion::identity(); n], vec![UnitQuaternion::identity(); n]);
    let mut b = vec![Vector3::repeat(f64::NAN); n];
    let r1 = run(&cfg, &s, Dt::Fixed(DT), None, &mut q1).unwrap();
    let r2 = run_with_bias(&cfg, &s, Dt::Fixed(DT), None, &mut q2, &mut b).unwrap();
    assert_eq!((q1.clone(), r1), (q2, r2));
    let mut f = Adaptive::new(Default::default(), Init::Fqa);
    for (x, want) in s.iter().zip(&b) {
        f.update(x, DT);
        assert_eq!(f.bias(), *want);
    }
    // At the end of the 3 s rest: the offset (plus the jitter's mean, 0.6e-3 rad/s).
    assert!((b[299] - Vector3::new(0.0106, -0.0044, 0.0026)).norm() < 2e-3, "{:?}", b[299]);
    // Offline: the offsets the scratch holds.
    let (mut var, mut sb, mut rest) = (vec![0.0; n], vec![Vector3::zeros(); n], vec![false; n]);
    let mut scratch = OfflineScratch { var: &mut var, bias: &mut sb, rest: &mut rest };
    let mut bo = vec![Vector3::repeat(f64::NAN); n];
    run_with_bias(&cfg, &s, Dt::Fixed(DT), Some(&mut scratch), &mut q1, &mut bo).unwrap();
    assert_eq!(bo, sb);
    // Other filters: untouched; a short `bias` is filled as far as it goes.
    let m = PipelineConfig::<f64>::new(FilterKind::Mahony, CompensationMode::Rest);
    let mut bm = vec![Vector3::repeat(7.0); n];
    run_with_bias(&m, &s, Dt::Fixed(DT), None, &mut q1, &mut bm).unwrap();
    assert!(bm.iter().all(|v| *v == Vector3::repeat(7.0)));
    let mut short = vec![Vector3::zeros(); 10];
    run_with_bias(&cfg, &s, Dt::Fixed(DT), None, &mut q1, &mut short).unwrap();
    assert_eq!(short[..], b[..10]);
}
