//! # drift-core
//!
//! `no_std`, allocation-free, panic-free orientation estimation from inertial sensors, after
//! Brock & Ohgi, "Intelligent drift reduction in inertial sensor orientation estimates using
//! elementary motion knowledge", Keio SFC Journal 16(1), 2016.
//!
//! ## A filter in one minute
//! Every filter is a type at the crate root with `Default` (the paper's weak preset, FQA
//! start from the first usable sample), one `update` per sample and the orientation out as a
//! plain `[w, x, y, z]` array, no trait import needed:
//!
//! ```
//! use drift_core::{Madgwick, Sample};
//!
//! let mut f = Madgwick::<f32>::default(); // weak preset (β = 0.05 rad/s), FQA start
//! let dt = 0.01; // s, 100 Hz
//! for _ in 0..100 {
//!     // One sample from the IMU driver: gyro rad/s, accelerometer m/s², magnetometer µT.
//!     let (g, a, m) = ([0.0, 0.0, 0.1], [0.0, 0.0, 9.81], [0.0, 20.0, -40.0]);
//!     f.update(&Sample::marg(g, a, m), dt); // Sample::imu(g, a) for a 6-axis sensor
//!     let [w, x, y, z] = f.wxyz(); // sensor → ENU
//!     assert!((w * w + x * x + y * y + z * z - 1.0).abs() < 1e-5);
//! }
//! ```
//!
//! (The README's "Rust" section holds the same loop; it is compiled as a doctest too.)
//!
//! The filters: [`GyroIntegration`] (GI, paper eq. 1-2), [`Madgwick`] (CF1, Madgwick et al.
//! 2011), [`Mahony`] (CF2, Mahony et al. 2008), [`Kalman`] (KF, Yun & Bachmann 2006) and
//! [`Adaptive`] (the project's filter, after VQF, Laidig & Seel 2023). Each has
//! `new(params, init)`, `update`, `quaternion`, `wxyz`, `reset`, `diagnostics`, `state` /
//! `set_state` and `params`; the [`OrientationFilter`] trait has the same methods for generic
//! code.
//!
//! The paper's whole chain (drift compensation in front of any filter, chosen at run time):
//! [`Pipeline`] with a [`PipelineConfig`] ([`FilterParams`] + [`CompensationMode`]), one
//! `update` per sample; or [`run`] over a recorded take (the first pass `auto` and `rest`
//! need, the adaptive filter's offline passes, and the index of the first row with an
//! orientation).
//!
//! Everything else (filter states, the compensation stage and its pieces, the motion
//! classifier, the rest detector, the FQA, offline scratch memory, the run-time filter enum)
//! is in [`advanced`].
//!
//! ## Conventions
//! - Quaternions are `[w, x, y, z]` and rotate the **sensor frame into the earth frame**:
//!   `v_earth = q ⊗ v_sensor ⊗ q*`.
//! - The earth frame is **ENU** (x East, y North, z Up); NED is a constant rotation at the
//!   edge ([`EarthFrame`]).
//! - SI units inside: rad/s, m/s^2, uT, seconds. The accelerometer reads +g on the up axis
//!   at rest.
//! - Every step takes `dt` in seconds; a fixed step from the sample rate or a varying one
//!   from timestamps both work.
//!
//! ## Layout (the pipeline is the layout)
//! raw sample (`sample`) → rest detection and gyro offset (`rest`) → motion classification
//! (`motion`) → drift compensation (`compensation`) → fusion filter (`filters`) →
//! orientation; `pipeline` puts them together.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod advanced;

mod compensation;
mod diagnostics;
mod filter;
// Public but hidden only for the earlier API's paths (`drift_core::filters::Madgwick`, ...);
// everything it exports is at the root or in `advanced`.
#[doc(hidden)]
pub mod filters;
mod fqa;
mod frame;
mod lowpass;
mod motion;
mod pipeline;
mod presets;
mod quat;
mod real;
mod rest;
mod sample;
mod saturation;
mod suit;
mod trig;
#[cfg(test)]
extern crate std;

/// The README's Rust examples, compiled and run by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;
#[cfg(test)]
mod state_proptest;

pub use compensation::CompensationMode;
pub use diagnostics::{Diagnostics, SkipReason, Step};
pub use filter::{Init, OrientationFilter};
pub use filters::{
    Adaptive, AdaptiveParams, GiParams, GyroIntegration, Integrator, Kalman, KalmanParams, Madgwick, MadgwickParams,
    Mahony, MahonyParams,
};
pub use frame::EarthFrame;
pub use motion::Category;
pub use nalgebra;
pub use pipeline::{run, Dt, FilterKind, FilterParams, Pipeline, PipelineConfig, RunError, RunReport};
pub use presets::Preset;
pub use real::Real;
pub use sample::Sample;
pub use suit::{MadgwickSuit, MahonySuit};

/// The adaptive filter's path in an earlier API (`drift_core::adaptive::Adaptive`), kept
/// (hidden) so that code written against it, such as the shared peer harness, still
/// compiles; `drift_core::filters::Madgwick` and the like still resolve too (`filters` is
/// public for that reason only). New code uses the crate root.
#[doc(hidden)]
pub mod adaptive {
    pub use crate::{Adaptive, AdaptiveParams};
}
