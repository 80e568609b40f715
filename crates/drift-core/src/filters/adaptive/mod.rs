//! The adaptive filter: drift's most accurate online estimator, and its offline variant.
//!
//! Design (each mechanism cites its source; none is copied code):
//!
//! 1. **Strapdown integration** of the bias-corrected gyroscope into a pseudo-inertial
//!    orientation `q_gyr` with the exact exponential map (Brock & Ohgi 2016, eq. (1)-(2),
//!    exact variant).
//! 2. **Inclination correction in the pseudo-inertial frame** (Laidig & Seel, "VQF: Highly
//!    accurate IMU orientation estimation with bias estimation and magnetic disturbance
//!    rejection", Information Fusion 91, 2023, doi:10.1016/j.inffus.2022.10.014, §3.2): the
//!    accelerometer is rotated by `q_gyr` and low-pass filtered there, where gravity moves
//!    only as slowly as the gyroscope drifts, while linear accelerations average out; a
//!    correction `q_acc` keeps that filtered vector vertical. High-impact samples (|a|
//!    far from g) can be held out of the filter ([`AdaptiveParams::acc_rejection`]).
//! 3. **Separate heading correction** (VQF §3.4): the field in the inclination-corrected
//!    frame gives a heading offset `delta` about the vertical, corrected with its own
//!    time constant, so a magnetic error never tilts the estimate
//!    ([`AdaptiveParams::separate_heading`]).
//! 4. **Magnetic disturbance rejection** (`magdist`): norm and dip against a learned
//!    reference pause, then slow, the heading correction.
//! 5. **Gyroscope offset** (`bias`): at every rest phase (the crate's one rest detector,
//!    `crate::rest`, VQF §3.3) and in motion from the corrections themselves.
//! 6. **Motion awareness** (Brock & Ohgi 2016 §4.2.1 and §6.2): the angular speed class of
//!    the crate's one motion classifier (`crate::motion`, over a sliding window) selects the
//!    inclination time constant.
//! 7. **Saturation** (issue 11, `crate::saturation`, docs/sport.md): the stage in front
//!    finds clipped gyroscope and accelerometer axes and how uncertain the orientation
//!    became; while it is, the inclination time constant is shortened, the accelerometer
//!    low-pass filter re-seeded at the first quasi-static sample and the in-motion offset
//!    frozen ([`AdaptiveParams::saturation_stage`]); at that sample gravity decides whether
//!    the bridged or the measured rate kept the orientation (`bridgecheck`,
//!    [`AdaptiveParams::bridge_check`]).
//!
//! Output: `q = R_z(delta) ⊗ q_acc ⊗ q_gyr`, sensor → ENU. One step is the gyroscope part
//! (`gyro`: 1, 5 at rest, 6), the accelerometer part (`acc`: 2, 5 in motion) and the
//! magnetometer part (`mag`: 3, 4), as VQF splits it.
//!
//! `offline` runs the same filter over a recorded take forward and backward with the
//! offset taken from every rest phase of the whole take, and blends the two passes.

mod acc;
pub(crate) mod bias;
mod bridgecheck;
mod coeffs;
mod filter;
mod gyro;
mod mag;
pub(crate) mod magcal;
pub(crate) mod magdist;
mod offline;
mod params;
mod state;

pub use filter::Adaptive;
pub use offline::{estimate_offline, estimate_offline_refined, OfflineReport, OfflineScratch, REFINE_ITERATIONS};
pub use params::AdaptiveParams;
pub use state::AdaptiveState;
