//! Parameters of the adaptive filter and the coefficients derived from them and `dt`.

use crate::motion::{ClassifierParams, OnlineParams};
use crate::rest::RestParams;
use crate::saturation::{RecoveryParams, SaturationParams};
use crate::Real;

const DEG: f64 = core::f64::consts::PI / 180.0;

/// Parameters of [`super::Adaptive`]: time constants in seconds, thresholds in SI units, so
/// nothing depends on the sample rate. Defaults are the one parameter set used for all data
/// (chosen on the tuning half of BROAD, see `docs/accuracy.md`). Every `bool` switches one
/// mechanism (a lever of the ablation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveParams<T: Real> {
    /// Time constant of the accelerometer low-pass filter in the pseudo-inertial frame
    /// (the inclination correction), s. Default 3.5 (VQF: 3.0). 0 = no filtering (the raw
    /// accelerometer sets the inclination each step).
    pub tau_acc: T,
    /// Damping ratio of the second-order low-pass filters (accelerometer and rest
    /// detector). Default 1/√2 (Butterworth, as VQF); 1.0 is critically damped.
    pub acc_lp_damping: T,
    /// Time constant of the heading correction from the magnetometer, s. Default 12
    /// (VQF: 9).
    /// 0 = the field sets the heading each step.
    pub tau_mag: T,
    /// Heading time constant of the offline forward and backward passes, s. Default 25.
    /// Longer than `tau_mag` because the blend of the two passes cancels their lags, so a
    /// slower heading correction only averages more field errors out (chosen on the tuning
    /// half with the offset refinement, docs/accuracy.md). Used by
    /// [`super::estimate_offline`] only.
    pub offline_tau_mag: T,
    /// Averaging start (VQF's initialisation, dlaidig/vqf `filterVec` and `kMagInit`): for
    /// the first `tau_acc` seconds the accelerometer low-pass filters output the mean of
    /// their inputs, and for the first `tau_mag` the heading gain is at least `1/N` at the
    /// N-th magnetometer sample (not while the field is rejected), so the start does not
    /// hang on one sample. Default `true`; not used from a given orientation
    /// ([`crate::Init::Given`]) nor by the offline passes (their blend covers the start).
    pub fast_start: bool,
    /// Estimate the gyroscope offset at every rest phase. Default `true`.
    pub rest_bias: bool,
    /// Estimate the gyroscope offset in motion from the inclination corrections (the
    /// Kalman filter of `bias.rs`, VQF 2023 §3.5). Default `true`. Needs `separate_heading`
    /// (a joint correction feeds magnetic errors into the inclination, which would be read
    /// as offset); ignored without it.
    pub motion_bias: bool,
    /// Steady-state standard deviation of the offset estimate in continuous motion, rad/s:
    /// sets the measurement variance of one in-motion sample, `σ⁴/V + σ²` (`bias.rs`).
    /// Larger is slower and quieter: the estimate's time constant is about
    /// `bias_forgetting_t · (σ / 0.1 °/s)²` (default: 9.8 s). Default 0.07 °/s (VQF's
    /// `biasSigmaMotion` 0.1 with its 100 s forgetting time; chosen with
    /// `bias_forgetting_t` on all bench suites, docs/accuracy.md). 0 = no in-motion update.
    pub bias_sigma_motion: T,
    /// `bias_sigma_motion` for a step without a magnetometer sample (6D, or a 9D take
    /// whose sample lacks the field), rad/s. Without a heading reference an error of the
    /// offset estimate turns the heading for good instead of for `tau_mag`, so a quieter
    /// estimate pays there. Default 0.15 °/s (chosen on the bench suites with `--no-mag`,
    /// docs/accuracy.md). 0 = no in-motion update without a magnetometer.
    pub bias_sigma_motion_6d: T,
    /// Estimate the offset in motion from the heading corrections too (9D): the heading
    /// correction is the drift of the offset's vertical component seen through the heading
    /// loop's first-order filter, as the inclination correction is for the horizontal
    /// components (`bias.rs`). Used only while the field has been trusted for `tau_mag`
    /// (a resumed correction after a disturbance carries the drift of the pause). Default
    /// `true`. Needs `motion_bias`.
    pub mag_bias: bool,
    /// Steady-state standard deviation of the offset from heading corrections alone, rad/s
    /// (as `bias_sigma_motion`). Default 0.1 °/s. 0 = no update.
    pub bias_sigma_mag: T,
    /// Largest offset per axis, rad/s, and the largest innovation one sample may bring.
    /// Default 3 °/s (VQF: 2 °/s; cheap gyroscopes reach 2 °/s before their temperature
    /// drift: 3 against 2 took the simulated set from 4.71 to 4.60°, 4.86 to 4.36° in 6D,
    /// and cost nothing elsewhere, docs/accuracy.md).
    pub bias_clip: T,
    /// Initial standard deviation of the offset, rad/s (the variance is also capped there).
    /// Default 0.5 °/s.
    pub bias_sigma_init: T,
    /// Steady-state standard deviation of the offset at a long rest, rad/s: sets the
    /// measurement variance of one raw rest sample, as `bias_sigma_motion` (rest time
    /// constant about `bias_forgetting_t · (σ / 0.1 °/s)²`, default 1.8 s). Default
    /// 0.03 °/s (VQF's `biasSigmaRest`). 0 = the rest rate replaces the estimate at once.
    pub bias_sigma_rest: T,
    /// Time in which the offset's standard deviation grows from 0 to 0.1 °/s without
    /// measurements, s (the process noise, VQF's `biasForgettingTime`): a random walk of
    /// 0.022 °/s/√s at the default 20 (VQF: 100 s, 0.01 °/s/√s; the simulated cheap gyros
    /// walk at 0.029 °/s/√s plus a temperature drift). Makes later rest phases count and
    /// lets the estimate follow a drifting offset in motion. 0 or less = no growth.
    pub bias_forgetting_t: T,
    /// The rest detector (the crate's one, shared with the compensation stage): deviation
    /// thresholds, largest plausible offset, minimum duration, low-pass time constant.
    /// Default [`RestParams::default`] (VQF's values: 2 °/s, 0.5 m/s², 1.5 s, 0.5 s; the
    /// offset at rest at most 2 °/s).
    pub rest: RestParams<T>,
    /// Limit high-impact accelerometer samples: the deviation of a sample from the current
    /// low-pass value (pseudo-inertial frame) is clipped to `acc_reject_th`. Default `false`
    /// (it costs accuracy on BROAD's fast translations, see docs/accuracy.md).
    pub acc_rejection: bool,
    /// Largest deviation a sample may contribute, m/s^2.
    /// Default 4.0.
    pub acc_reject_th: T,
    /// Standard gravity used by the rejection test, m/s^2. Default 9.81.
    pub gravity: T,
    /// Correct the heading about the vertical only, separately from the inclination.
    /// Default `true`; `false` applies the magnetometer correction as a full 3D rotation
    /// (magnetic errors then tilt the estimate, as in Madgwick's or Mahony's filter).
    pub separate_heading: bool,
    /// Detect magnetic disturbances (norm and dip vs a learned reference) and pause or slow
    /// the heading correction. Default `true`.
    pub mag_rejection: bool,
    /// Relative field-norm threshold. Default 0.1.
    pub mag_norm_th: T,
    /// Fit the magnetometer's hard-iron offset from the take and subtract it once the data
    /// observe it in every direction and it explains the variation of the field norm
    /// (`magcal/mod.rs`: an uncalibrated magnetometer, or one next to magnetised parts of
    /// the device). Default `true`.
    pub mag_hard_iron: bool,
    /// Fit the soft-iron (scale and cross-axis) errors with the offset, an ellipsoid, where
    /// the take turns the sensor through most directions and the ellipsoid explains what
    /// the sphere leaves (`magcal/soft.rs`); needs `mag_hard_iron`. Default `true`.
    pub mag_soft_iron: bool,
    /// Memory of the hard-iron fit, s: the first `mag_hard_iron_tau` are averaged, later
    /// samples forgotten with this time constant. Default 120.
    pub mag_hard_iron_tau: T,
    /// Dip-angle threshold, rad. Default 10°.
    pub mag_dip_th: T,
    /// Time constant of the current-field low-pass filter, s. Default 0.05.
    pub mag_current_tau: T,
    /// Time constant of the reference adaptation, s. Default 20.
    pub mag_ref_tau: T,
    /// Time a consistent field must hold to become the first reference, s. Default 5.
    pub mag_new_first_t: T,
    /// Time a consistent new field must hold to replace the reference, s. Default 20.
    pub mag_new_t: T,
    /// Angular motion a replacing field must have been seen through, rad. Default 400°
    /// (20 °/s over 20 s), so a field fixed to the sensor is not learned while at rest.
    pub mag_new_min_motion: T,
    /// Disturbance time after which the heading correction resumes at a reduced gain, s.
    /// Default 60.
    pub mag_max_rejection_t: T,
    /// Undisturbed time before the full heading gain returns, s. Default 0.5.
    pub mag_min_undisturbed_t: T,
    /// Heading gain factor after the maximum rejection time (0..1). Default 0.5.
    pub mag_late_factor: T,
    /// Heading gain factor while the field is disturbed, online (0..1). Default 0 (paused).
    pub mag_disturbed_factor: T,
    /// The same factor in the offline forward and backward passes. Default 0.3: there a
    /// gyro-only stretch drifts in both passes while a slowed correction is averaged by the
    /// blend (tuning half: 0 → 1.09, 0.1 → 1.08, 0.3 → 1.07, 1 → 1.05; 0.3 keeps a
    /// threefold slower correction against long disturbances the tuning half lacks).
    pub offline_mag_disturbed_factor: T,
    /// Motion awareness (Brock & Ohgi 2016 §6.2): the angular speed class selects the
    /// inclination time constant `tau_acc * tau_acc_scale[class]`. Default `false`.
    pub motion_gains: bool,
    /// Inclination time-constant factors for speed classes L, M, H (used only with
    /// `motion_gains`). Default [1, 0.7, 0.5]: trust the accelerometer sooner when fast.
    pub tau_acc_scale: [T; 3],
    /// The speed classes (used only with `motion_gains`): the crate's one motion
    /// classifier, shared with the compensation stage. Default [`ClassifierParams::default`]
    /// (the paper's 400 and 800 °/s, §4.2.1).
    pub classifier: ClassifierParams<T>,
    /// Its sliding window and hysteresis (used only with `motion_gains`). Default
    /// [`OnlineParams::default`] (2 s window, 40 °/s hysteresis).
    pub window: OnlineParams<T>,
    /// Run the saturation stage (issue 11, [`crate::advanced::Saturation`]) in front of the
    /// online filter: it finds clipped gyroscope and accelerometer axes (learned rails, or
    /// the full scales in `saturation`), counts them
    /// ([`super::Adaptive::saturation_diagnostics`]) and estimates how uncertain the
    /// orientation became (`σ`, rad, from the angle a clip hid); while `σ` is above its
    /// threshold the inclination converges fast (`recovery_tau_acc_min`), the
    /// accelerometer low-pass filter is re-seeded at the first quasi-static sample and the
    /// in-motion offset estimate is frozen (its corrections are orientation error then).
    /// Default `true`. Where nothing clips `σ` stays 0 and the output is bit for bit the
    /// filter's without the stage. `false` = no stage.
    pub saturation_stage: bool,
    /// The stage's parameters. Full scales, when known: `saturation.gyro.full_scale`
    /// (rad/s) and `saturation.acc.full_scale` (m/s^2); `None` (default) = the rails are
    /// learned from the data. Default [`SaturationParams::default`] with stricter
    /// quasi-static moments for the recovery: `recovery.qs_rate` = 0.2 rad/s and
    /// `recovery.qs_acc` = 0.2 m/s^2 (the stage's own 0.5 and 0.5 let the re-seed take the
    /// inclination from a moment still in motion; docs/sport.md).
    pub saturation: SaturationParams<T>,
    /// Shortest inclination time constant while recovering from a clip, s: the time
    /// constant becomes `tau_acc / 2^k` with `2^k ≤ 1 + σ/σ₀` (σ₀ the stage's recovery
    /// threshold, `k` = 1..4), not below this. Default 0.6 (sport suite, docs/sport.md: 0.3
    /// let the fast translations of BROAD clipped at 300 °/s tilt the estimate, 49° against
    /// 11° with `bridge_gyro`; 1.5 gives 21.9° against 21.2° on the suite). 0 = down to
    /// `tau_acc / 16`.
    pub recovery_tau_acc_min: T,
    /// Shortest heading time constant while recovering from a clip, s: at the quasi-static
    /// samples of a recovery the heading correction's time constant becomes
    /// `tau_mag / 2^k` (the same `k`), not below this, so the magnetometer restores the
    /// heading the clip lost as the accelerometer restores the inclination (the offset is
    /// not learned from those corrections). Default 0.5 (with the default `tau_mag` of
    /// 12 s the shortest is then `tau_mag / 16` = 0.75 s). Clipped BROAD trials of the
    /// sport suite (docs/sport.md), with the default `recovery_mag_restart`: 12.10° with
    /// none, 11.54° with 1 s, 11.39° with 0.5 s or 0.25 s. Infinite = no heading recovery.
    pub recovery_tau_mag_min: T,
    /// Uncertainty of the clipped angle, rad, from which the re-seeding quasi-static samples
    /// of a recovery also restart the heading as at the start (the fast start of VQF
    /// `updateMag`: gain 1, 1/2, 1/3, … for `tau_mag`, averaging the field's heading, not
    /// while the field is rejected; the offset is not learned while the recovery lasts).
    /// Default 0: at every still moment of every recovery (since the re-arm at every still
    /// moment, 2026-12-25: sport suite 12.93° with 0.15 → 12.34°, offline 10.37° → 9.74°,
    /// simulated 15.05° → 14.01°, the golf swing at ±500 °/s 58.1° → 38.7°; 0.07 12.38°,
    /// 0.1 12.68°; clipped BROAD 10.14° either way). Before that re-arm 0.15 was the best:
    /// 18.58° against 20.04° at 0 (docs/sport.md). Infinite = never.
    pub recovery_mag_restart: T,
    /// Integrate the stage's bridged rate (its estimate of the clipped excess) instead of
    /// the measured one. Default `false`: measured on the sport suite (docs/sport.md),
    /// bridging wins where a clip is one bump over the rail (throw at ±2000 °/s: 21.8 →
    /// 3.5°) and loses where clipped back-and-forth motion cancels (BROAD at 300/500 °/s,
    /// suite mean 24.6° against 21.2° without).
    pub bridge_gyro: bool,
    /// Let the accelerometer decide, per clipped stretch, whether the bridged excess
    /// belongs in the orientation (`bridgecheck.rs`): the rate the filter does not
    /// integrate is integrated alongside from the first sample the stage changed, and at
    /// the next quasi-static sample the filter takes that hypothesis (and integrates its
    /// rate from then on) if it puts gravity closer to the measured specific force by more
    /// than `bridge_check_margin`; `bridge_gyro` is then only the first hypothesis. Default
    /// `true`: sport suite 14.29° → 12.93° online (simulated 17.46° → 15.05°; clipped BROAD
    /// unchanged, its clips rarely end in a quasi-static moment) and 11.21° → 10.37°
    /// offline (the check in every pass); `bridge_gyro` alone 17.40° (before the re-arm;
    /// docs/sport.md). Nothing changes where the stage changes no rate.
    pub bridge_check: bool,
    /// The margin of `bridge_check`, rad. Default 2° (the tilt noise of one quasi-static
    /// sample is about 1°; before the re-arm, sport suite 14.26° with 1° as with 2°, 14.32°
    /// with 4°).
    pub bridge_check_margin: T,
    /// Run the bridge check in the offline forward and backward passes too (their first,
    /// online pass runs it with `bridge_check`). Default `true` (sport suite offline 11.21°
    /// → 10.37°).
    pub offline_bridge_check: bool,
    /// Weight of the saturation stage's uncertainty in the offline blend: each pass's
    /// variance grows by `(w · σ / σ₀)²` (σ the stage's uncertainty of the clipped angle,
    /// σ₀ its recovery threshold), so that after a clip the pass that has not yet crossed
    /// it (the backward one) carries the orientation until the other has recovered; used
    /// only on takes with a magnetometer. Default 10 (sport suite offline 9.65° → 7.62°,
    /// simulated ±500 °/s 16.97° → 10.62°, clipped BROAD 8.14° → 7.77°; 0.1 / 1 / 3 / 30:
    /// 8.96 / 7.97 / 7.75 / 7.59; without a magnetometer 16.66° → 17.37°, so not there;
    /// docs/sport.md). 0 = heading confidence only (the default before).
    pub offline_clip_blend: T,
    /// Largest offset shift the offline refinement in motion accepts, rad/s (its step 4;
    /// a larger mean correction rate is the motion's, not an offset, and ends the
    /// refinement). Default 1 °/s: every BROAD, sim and rates take stays below 0.2 °/s
    /// (a category take of the simulator between 0.5 and 1: 4.58° against 4.59° with a
    /// bound of 0.5), the simulated sprints and clipped BROAD trials reach 1.4-2 °/s. Sport
    /// suite offline 12.87° → 10.37° (before the re-arm, bounds 0.3 to 1 gave the same, 1.5
    /// 12.27° against 12.09°; docs/sport.md).
    /// Infinite = no bound.
    pub offline_refine_max: T,
    /// Re-arm the recovery at every still moment: the first sample of every run of
    /// quasi-static samples re-seeds the inclination (and, while the clip's uncertainty is
    /// large, restarts the heading), not only the first of the recovery. Default `true`.
    /// A rate passing through zero mid-swing with `|a| ≈ g` makes a one-sample quasi-static
    /// run that took the only re-seed (the kick at ±500 °/s: 93.5° → 56.5°), and a swing
    /// that clips again within the recovery of the one before kept its loss (six clipped
    /// yaw swings 2 s apart, RMS over the quiet samples: 81° → 0.0°). Sport suite 14.29° →
    /// 12.93° (simulated 17.46° → 15.05°, clipped BROAD 10.14° → 10.14°), offline 12.09° →
    /// 10.37° (docs/sport.md).
    pub rearm_recovery: bool,
    /// Longest time the inclination re-seeded at a still moment of a recovery averages the
    /// quasi-static samples that follow (the running mean of their specific force, as at
    /// the start), s; the low-pass filter continues from that mean at the first sample in
    /// motion. Default 1 (sport suite 12.34° → 12.20°, offline 9.74° → 9.65°; 0.3 and
    /// 1-3.5 give the same; nothing changes where nothing clips; docs/sport.md). 0 = the
    /// re-seed takes its one sample (the default before): a still moment's first sample
    /// passes the stage's test with up to 2 m/s² of linear acceleration across gravity
    /// (`|a|` within `qs_acc` of g), a tilt of up to 12°.
    pub recovery_average_t: T,
    /// Hold the accelerometer out of the inclination correction while its clipped samples
    /// are dense (at least `skip_clipped_acc_density` of the recent samples have a
    /// clipped axis) and the stage is not recovering from a gyroscope clip: a clipped
    /// sample has lost part of the specific force, and where many clip the samples no
    /// longer average to gravity (the simulated sprint's foot clips 30 % of its samples at
    /// ±16 g; their mean in the earth frame tilts by 50°); the bias-corrected gyroscope
    /// carries the inclination meanwhile. Default `true`. Sport suite 18.58° → 17.15°,
    /// measured with the stage's own quasi-static test (the foot's sprint at ±2000 °/s
    /// 58.7° → 5.8°); no other suite clips so densely (docs/sport.md). Holding out only the clipped samples biases the average the other
    /// way (6.4° → 63.9° on the shank's sprint).
    pub skip_clipped_acc: bool,
    /// Hold it out also while recovering from a gyroscope clip. Default `false`: then the
    /// accelerometer is the only source of the inclination.
    pub skip_clipped_acc_recovering: bool,
    /// Fraction of recent accelerometer samples with a clipped axis from which
    /// `skip_clipped_acc` holds the accelerometer out, 0-1. Default 0.2 (sport suite
    /// 17.15°; 0.1 17.22°, 0.05 17.29°; the isolated clips of a throw or a landing stay
    /// below 0.05, the foot's sprint reaches 0.4).
    pub skip_clipped_acc_density: T,
    /// Time constant of that fraction (an exponential average), s. Default 1.0 (0.5 s
    /// 17.22°, 2 s 17.25° at a density of 0.1).
    pub clip_density_tau: T,
    /// Run the stage in the offline forward and backward passes too
    /// ([`super::estimate_offline`]; its first, online pass always runs it). Default `true`
    /// since 2026-12-25: with the heading recovery and the dense-clip hold the passes gain
    /// from it (sport suite 20.64° → 17.54°, clipped BROAD 12.93° → 10.48°, simulated sport
    /// 26.51° → 22.92°; BROAD, sim, rates and categories unchanged, docs/sport.md). Before
    /// those the recovery gain of one pass misled the variance-weighted blend (20.34° →
    /// 25.36°).
    pub offline_saturation_stage: bool,
}

impl<T: Real> Default for AdaptiveParams<T> {
    fn default() -> Self {
        Self {
            tau_acc: T::lit(3.5),
            acc_lp_damping: T::lit(core::f64::consts::FRAC_1_SQRT_2),
            tau_mag: T::lit(12.0),
            offline_tau_mag: T::lit(25.0),
            fast_start: true,
            rest_bias: true,
            motion_bias: true,
            bias_sigma_motion: T::lit(0.07 * DEG),
            bias_sigma_motion_6d: T::lit(0.15 * DEG),
            mag_bias: true,
            bias_sigma_mag: T::lit(0.1 * DEG),
            bias_clip: T::lit(3.0 * DEG),
            bias_sigma_init: T::lit(0.5 * DEG),
            bias_sigma_rest: T::lit(0.03 * DEG),
            bias_forgetting_t: T::lit(20.0),
            rest: RestParams::default(),
            acc_rejection: false,
            acc_reject_th: T::lit(4.0),
            gravity: T::lit(9.81),
            separate_heading: true,
            mag_rejection: true,
            mag_norm_th: T::lit(0.1),
            mag_hard_iron: true,
            mag_soft_iron: true,
            mag_hard_iron_tau: T::lit(120.0),
            mag_dip_th: T::lit(10.0 * DEG),
            mag_current_tau: T::lit(0.05),
            mag_ref_tau: T::lit(20.0),
            mag_new_first_t: T::lit(5.0),
            mag_new_t: T::lit(20.0),
            mag_new_min_motion: T::lit(400.0 * DEG),
            mag_max_rejection_t: T::lit(60.0),
            mag_min_undisturbed_t: T::lit(0.5),
            mag_late_factor: T::lit(0.5),
            mag_disturbed_factor: T::zero(),
            offline_mag_disturbed_factor: T::lit(0.3),
            motion_gains: false,
            tau_acc_scale: [T::one(), T::lit(0.7), T::lit(0.5)],
            classifier: ClassifierParams::default(),
            window: OnlineParams::default(),
            saturation_stage: true,
            saturation: SaturationParams {
                recovery: RecoveryParams { qs_rate: T::lit(0.2), qs_acc: T::lit(0.2), ..RecoveryParams::default() },
                ..SaturationParams::default()
            },
            recovery_tau_acc_min: T::lit(0.6),
            recovery_tau_mag_min: T::lit(0.5),
            recovery_mag_restart: T::zero(),
            bridge_gyro: false,
            bridge_check: true,
            rearm_recovery: true,
            recovery_average_t: T::one(),
            bridge_check_margin: T::lit(2.0 * DEG),
            offline_bridge_check: true,
            offline_clip_blend: T::lit(10.0),
            offline_refine_max: T::lit(1.0 * DEG),
            skip_clipped_acc: true,
            skip_clipped_acc_recovering: false,
            skip_clipped_acc_density: T::lit(0.2),
            clip_density_tau: T::lit(1.0),
            offline_saturation_stage: true,
        }
    }
}
