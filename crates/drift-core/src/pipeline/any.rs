//! Choosing the fusion filter at run time: an enum over the concrete filters (no boxes,
//! so it works in `no_std`), behind the one [`OrientationFilter`] trait.

use super::config::{FilterKind, FilterParams};
use crate::diagnostics::{Diagnostics, Step};
use crate::filter::{Init, OrientationFilter, StateError};
use crate::filters::{
    Adaptive, AdaptiveState, GiState, GyroIntegration, Kalman, KalmanState, Madgwick, MadgwickState, Mahony,
    MahonyState,
};
use crate::sample::Sample;
use crate::Real;
use nalgebra::UnitQuaternion;

/// The state of whichever filter runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AnyState<T: Real> {
    /// GI state.
    Gi(GiState<T>),
    /// Madgwick state.
    Madgwick(MadgwickState<T>),
    /// Mahony state.
    Mahony(MahonyState<T>),
    /// Kalman state.
    Kalman(KalmanState<T>),
    /// Adaptive filter state.
    Adaptive(AdaptiveState<T>),
}

/// One of the concrete filters, chosen at run time.
// The adaptive filter (with its saturation stage) is the largest variant by far; boxing it
// is no option without allocation, and the enum stays `Copy`.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub enum AnyFilter<T: Real> {
    /// GI.
    Gi(GyroIntegration<T>),
    /// Madgwick.
    Madgwick(Madgwick<T>),
    /// Mahony.
    Mahony(Mahony<T>),
    /// Kalman.
    Kalman(Kalman<T>),
    /// Adaptive filter.
    Adaptive(Adaptive<T>),
}

macro_rules! each {
    ($self:expr, $f:ident => $e:expr) => {
        match $self {
            AnyFilter::Gi($f) => $e,
            AnyFilter::Madgwick($f) => $e,
            AnyFilter::Mahony($f) => $e,
            AnyFilter::Kalman($f) => $e,
            AnyFilter::Adaptive($f) => $e,
        }
    };
}

impl<T: Real> AnyFilter<T> {
    /// Which filter this is.
    pub fn kind(&self) -> FilterKind {
        match self {
            AnyFilter::Gi(_) => FilterKind::Gi,
            AnyFilter::Madgwick(_) => FilterKind::Madgwick,
            AnyFilter::Mahony(_) => FilterKind::Mahony,
            AnyFilter::Kalman(_) => FilterKind::Kalman,
            AnyFilter::Adaptive(_) => FilterKind::Adaptive,
        }
    }

    /// The filter's own gyro-offset estimate, rad/s (the adaptive filter's; the others
    /// estimate none).
    #[inline]
    pub(crate) fn gyro_bias(&self) -> Option<nalgebra::Vector3<T>> {
        match self {
            AnyFilter::Adaptive(f) => Some(f.bias()),
            _ => None,
        }
    }

    /// The adaptive filter's saturation counters and bridge-check switches (with its
    /// saturation stage; the others have none).
    pub(crate) fn saturation(&self) -> Option<(crate::saturation::SaturationDiagnostics, u32)> {
        match self {
            AnyFilter::Adaptive(f) => f.clipping(),
            _ => None,
        }
    }
}

impl<T: Real> OrientationFilter<T> for AnyFilter<T> {
    type Params = FilterParams<T>;
    type State = AnyState<T>;

    fn new(c: FilterParams<T>, init: Init<T>) -> Self {
        match c {
            FilterParams::Gi(p) => AnyFilter::Gi(GyroIntegration::new(p, init)),
            FilterParams::Madgwick(p) => AnyFilter::Madgwick(Madgwick::new(p, init)),
            FilterParams::Mahony(p) => AnyFilter::Mahony(Mahony::new(p, init)),
            FilterParams::Kalman(p) => AnyFilter::Kalman(Kalman::new(p, init)),
            FilterParams::Adaptive(p) => AnyFilter::Adaptive(Adaptive::new(p, init)),
        }
    }

    #[inline]
    fn update(&mut self, s: &Sample<T>, dt: T) -> Step {
        each!(self, f => f.update(s, dt))
    }

    #[inline]
    fn quaternion(&self) -> UnitQuaternion<T> {
        each!(self, f => f.quaternion())
    }

    fn reset(&mut self) {
        each!(self, f => f.reset())
    }

    fn diagnostics(&self) -> Diagnostics {
        each!(self, f => f.diagnostics())
    }

    fn state(&self) -> AnyState<T> {
        match self {
            AnyFilter::Gi(f) => AnyState::Gi(f.state()),
            AnyFilter::Madgwick(f) => AnyState::Madgwick(f.state()),
            AnyFilter::Mahony(f) => AnyState::Mahony(f.state()),
            AnyFilter::Kalman(f) => AnyState::Kalman(f.state()),
            AnyFilter::Adaptive(f) => AnyState::Adaptive(f.state()),
        }
    }

    /// Replaces the state; a state of another filter kind is refused with
    /// [`StateError::WrongKind`] (and the filter left unchanged).
    fn set_state(&mut self, s: AnyState<T>) -> Result<(), StateError> {
        match (self, s) {
            (AnyFilter::Gi(f), AnyState::Gi(s)) => f.set_state(s),
            (AnyFilter::Madgwick(f), AnyState::Madgwick(s)) => f.set_state(s),
            (AnyFilter::Mahony(f), AnyState::Mahony(s)) => f.set_state(s),
            (AnyFilter::Kalman(f), AnyState::Kalman(s)) => f.set_state(s),
            (AnyFilter::Adaptive(f), AnyState::Adaptive(s)) => f.set_state(s),
            _ => Err(StateError::WrongKind),
        }
    }

    fn params(&self) -> FilterParams<T> {
        match self {
            AnyFilter::Gi(f) => FilterParams::Gi(f.params()),
            AnyFilter::Madgwick(f) => FilterParams::Madgwick(f.params()),
            AnyFilter::Mahony(f) => FilterParams::Mahony(f.params()),
            AnyFilter::Kalman(f) => FilterParams::Kalman(f.params()),
            AnyFilter::Adaptive(f) => FilterParams::Adaptive(f.params()),
        }
    }
}
