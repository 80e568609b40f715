//! The adaptive filter's state: everything that changes per sample (`Copy`: save and
//! resume a run), and its validation for `set_state`.

use super::bias::Bias;
use super::magcal::MagCal;
use super::magdist::MagDist;
use super::params::AdaptiveParams;
use crate::diagnostics::Diagnostics;
use crate::filter::{check, valid_q, Init, StateError};
use crate::lowpass::Lowpass3;
use crate::motion::WindowState;
use crate::rest::RestState;
use crate::saturation::SaturationState;
use crate::Real;
use nalgebra::{UnitQuaternion, Vector3};

/// Everything the adaptive filter changes per sample (`Copy`: save and resume a run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveState<T: Real> {
    /// The output orientation `R_z(delta) ⊗ q_acc ⊗ q_gyr`, sensor → ENU.
    pub(crate) q: UnitQuaternion<T>,
    /// `false` while waiting for the FQA start.
    pub(crate) started: bool,
    /// Strapdown integral of the bias-corrected gyroscope (pseudo-inertial frame).
    pub(crate) q_gyr: UnitQuaternion<T>,
    /// Inclination correction (earth frame, about horizontal axes).
    pub(crate) q_acc: UnitQuaternion<T>,
    /// Heading correction about the vertical, rad.
    pub(crate) delta: T,
    /// `R_z(delta)`, kept with `delta`: each heading step turns both by the same increment
    /// (the heading error is measured against `q_delta`).
    pub(crate) q_delta: UnitQuaternion<T>,
    /// Accelerometer low-pass filter in the `q_gyr` frame.
    pub(crate) acc_lp: Lowpass3<T>,
    /// Averaging start of the accelerometer low-pass filters: samples and seconds so far
    /// (averaging while below `tau_acc`).
    pub(crate) acc_init: (u32, T),
    /// Lower bound of the heading gain at the start, `1/N` for the N-th magnetometer step
    /// until it falls below `dt / tau_mag` (VQF's `kMagInit`); 0 when over.
    pub(crate) mag_init_k: T,
    /// Gyroscope offset estimate.
    pub(crate) bias: Bias<T>,
    /// Low-pass filtered first two rows of the sensor → earth rotation (the regressor of
    /// the in-motion offset estimate).
    pub(crate) r_lp: [Lowpass3<T>; 2],
    /// Low-pass filtered `(R b̂)_x, (R b̂)_y` (z unused): the estimate seen through the same
    /// filter as the regressor.
    pub(crate) rb_lp: Lowpass3<T>,
    /// The heading loop's first-order low-pass of the earth z row of `R` (sensor frame) and
    /// of `(R b̂)_z`, in `.0` and `.1`; `.2` false until started (`mag_bias`).
    pub(crate) rz_lp: (Vector3<T>, T, bool),
    /// Rest detector.
    pub(crate) rest: RestState<T>,
    /// Magnetic disturbance detector.
    pub(crate) mag: MagDist<T>,
    /// The magnetometer's hard- and soft-iron fit (`mag_hard_iron`, `mag_soft_iron`).
    pub(crate) mag_cal: MagCal<T>,
    /// Motion classifier over a sliding window (`motion_gains`).
    pub(crate) window: WindowState<T>,
    /// Heading gain factor of the last magnetometer step (1 trusted, 0 paused).
    pub(crate) mag_factor: T,
    /// Accelerometer samples held out as high-impact.
    pub(crate) acc_rejected: u32,
    /// The step the coefficients were derived for, s (0: not yet). Part of the state so
    /// that a resumed run derives the same coefficients (they are kept while `dt` stays
    /// within 1 % of it).
    pub(crate) coeff_dt: T,
    /// The saturation stage (`saturation_stage`).
    pub(crate) sat: SaturationState<T>,
    /// While recovering from a bridged clip: the accelerometer low-pass filter has been
    /// re-seeded at a quasi-static sample (cleared when the recovery ends).
    pub(crate) rec_seeded: bool,
    /// Samples and seconds of the running mean since the last re-seed
    /// (`recovery_average_t`); `(0, _)` when none runs.
    pub(crate) rec_avg: (u32, T),
    /// Fraction of recent accelerometer samples with a clipped axis (exponential average
    /// over `clip_density_tau`; `skip_clipped_acc`).
    pub(crate) acc_clip_frac: T,
    /// The open bridge check (`bridge_check`, `bridgecheck.rs`): `q_gyr` integrated with
    /// the rate the filter does not use since the stage first changed a rate.
    pub(crate) check: Option<UnitQuaternion<T>>,
    /// The stage's quasi-static flag of the previous step (`rearm_recovery`).
    pub(crate) prev_quasi_static: bool,
    /// The bridge check's last winner: `true` when the bridged rate is integrated.
    pub(crate) prefer_bridged: bool,
    /// Times the bridge check switched `q_gyr` to the other hypothesis.
    pub(crate) bridge_switches: u32,
    /// Step counters.
    pub(crate) diag: Diagnostics,
}

/// The part of the state a failed step restores: every field but the motion classifier's
/// window (saved apart, and only when `motion_gains` updates it: it is the bulk of the state,
/// and copying it every step cost a tenth of the step), the saturation stage's state (it
/// runs in front of the filter on the raw, finite gyroscope sample and keeps what it saw,
/// as a separate stage would; copying its ~1.3 kB every step cost a seventh of the step),
/// the magnetometer fit (it too only averages the raw finite field) and the step counters. Listed once
/// here; a field of `AdaptiveState` missing from the list does not compile (the exhaustive
/// pattern in `rollback_point`).
macro_rules! rollback {
    ($($f:ident: $t:ty),* $(,)?) => {
        /// The fields a failed step restores (see [`AdaptiveState::rollback_point`]).
        #[derive(Clone, Copy)]
        pub(super) struct Rollback<T: Real> {
            $($f: $t,)*
        }

        impl<T: Real> AdaptiveState<T> {
            /// The fields a failed step restores.
            #[inline(always)]
            pub(super) fn rollback_point(&self) -> Rollback<T> {
                // Every field is either restored or named here as kept.
                let AdaptiveState { $($f: _,)* window: _, sat: _, mag_cal: _, diag: _ } = self;
                Rollback { $($f: self.$f,)* }
            }

            /// Restores them.
            #[inline(always)]
            pub(super) fn roll_back(&mut self, r: Rollback<T>) {
                $(self.$f = r.$f;)*
            }
        }
    };
}

rollback!(
    q: UnitQuaternion<T>,
    started: bool,
    q_gyr: UnitQuaternion<T>,
    q_acc: UnitQuaternion<T>,
    delta: T,
    q_delta: UnitQuaternion<T>,
    acc_lp: Lowpass3<T>,
    acc_init: (u32, T),
    mag_init_k: T,
    bias: Bias<T>,
    r_lp: [Lowpass3<T>; 2],
    rb_lp: Lowpass3<T>,
    rz_lp: (Vector3<T>, T, bool),
    rest: RestState<T>,
    mag: MagDist<T>,
    mag_factor: T,
    acc_rejected: u32,
    coeff_dt: T,
    rec_seeded: bool,
    rec_avg: (u32, T),
    acc_clip_frac: T,
    check: Option<UnitQuaternion<T>>,
    prefer_bridged: bool,
    prev_quasi_static: bool,
    bridge_switches: u32,
);

impl<T: Real> AdaptiveState<T> {
    pub(super) fn fresh(p: &AdaptiveParams<T>, init: &Init<T>) -> Self {
        let (q, started) = init.attitude();
        // A given orientation is trusted: no averaging start (the offline backward pass
        // starts from the forward pass's last orientation); nor without `fast_start`.
        let given = matches!(init, Init::Given(_)) || !p.fast_start;
        Self {
            q,
            started,
            q_gyr: q,
            q_acc: UnitQuaternion::identity(),
            delta: T::zero(),
            q_delta: UnitQuaternion::identity(),
            acc_lp: Lowpass3::default(),
            acc_init: (0, if given { T::lit(1e30) } else { T::zero() }),
            mag_init_k: if given { T::zero() } else { T::one() },
            bias: Bias::new(p.bias_sigma_init * p.bias_sigma_init),
            r_lp: [Lowpass3::default(); 2],
            rb_lp: Lowpass3::default(),
            rz_lp: (Vector3::zeros(), T::zero(), false),
            rest: RestState::default(),
            mag: MagDist::default(),
            mag_cal: MagCal::default(),
            window: WindowState::default(),
            mag_factor: T::one(),
            acc_rejected: 0,
            coeff_dt: T::zero(),
            sat: SaturationState::default(),
            rec_seeded: false,
            rec_avg: (0, T::zero()),
            acc_clip_frac: T::zero(),
            check: None,
            prefer_bridged: p.bridge_gyro,
            prev_quasi_static: false,
            bridge_switches: 0,
            diag: Diagnostics::default(),
        }
    }

    /// `q_acc ⊗ q_gyr`, reusing `cached` when the caller already formed it.
    #[inline(always)]
    pub(super) fn q_acc_gyr(&self, cached: Option<UnitQuaternion<T>>) -> UnitQuaternion<T> {
        match cached {
            Some(q) => q,
            None => crate::quat::small::umul(&self.q_acc, &self.q_gyr),
        }
    }

    /// The state with its quaternions renormalised, or an error when a value is
    /// non-finite or out of range.
    pub(super) fn validated(mut self) -> Result<Self, StateError> {
        self.q = valid_q(&self.q)?;
        self.q_gyr = valid_q(&self.q_gyr)?;
        self.q_acc = valid_q(&self.q_acc)?;
        self.q_delta = valid_q(&self.q_delta)?;
        if let Some(q) = self.check {
            self.check = Some(valid_q(&q)?);
        }
        check(
            self.delta.finite()
                && self.mag_factor.finite()
                && self.acc_lp.is_finite()
                && self.acc_init.1.finite()
                && self.mag_init_k.finite()
                && self.r_lp.iter().all(Lowpass3::is_finite)
                && self.rb_lp.is_finite()
                && crate::sample::finite3(&self.rz_lp.0)
                && self.rz_lp.1.finite()
                && self.bias.is_valid()
                && self.rest.is_valid()
                && self.mag.is_finite()
                && self.mag_cal.is_finite()
                && self.window.is_valid()
                && self.acc_clip_frac.finite()
                && self.rec_avg.1.finite()
                && self.coeff_dt.finite()
                && self.coeff_dt >= T::zero(),
        )?;
        Ok(self)
    }
}
