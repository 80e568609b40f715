//! Online calibration of the magnetometer from the take itself: the hard-iron offset `o`
//! (uT, sensor frame) and, where the data determine it, the soft-iron matrix `S` that make
//! the field norm constant, `|S (m − o)| = r`.
//!
//! A magnetometer whose offset was never calibrated (or whose device carries its own
//! magnetised parts) measures `m = h + o`: the norm `|m|` then changes with the orientation,
//! the heading it gives is wrong by up to `asin(|o| / |h_horizontal|)`, and a disturbance
//! detector sees a field that never settles. The offset is the centre of the sphere the
//! samples lie on (the linear sphere fit: `|m|² = 2 m·o + (r² − |o|²)` is linear in `o`
//! and `c = r² − |o|²`; the hard-iron-only case of the batch least-squares start of
//! J. F. Vasconcelos et al., "Geometric approach to strapdown magnetometer calibration in
//! sensor frame", IEEE Trans. Aerosp. Electron. Syst. 47(2), 2011). Scale and cross-axis
//! errors (soft iron, `m = A h + o`) turn the sphere into an ellipsoid; a few per cent of
//! them still turn the heading by several degrees as the sensor tilts. The ellipsoid is the
//! same linear least-squares problem with five more unknowns ([`soft`]). The normal
//! equations are kept as weighted means (the first `tau` seconds averaged, then forgotten
//! with time constant `tau`), centred on the first sample so that `f32` keeps its digits,
//! and solved every [`SOLVE_T`] seconds.
//!
//! A fit is used only when the data say so:
//! - **plausible**: the radius within a factor of two of the RMS field norm;
//! - **observed**: the samples spread over the sphere in every direction, the smallest
//!   eigenvalue of their covariance at least `(SPREAD · r)²` (a full rotation gives
//!   `r²/3`; one axis of rotation leaves the offset along it unknown);
//! - **explained**: the offset explains most of the variation of `|m|²`: the fit's residual
//!   at most [`EXPLAINED`] of the residual of the sphere about the sensor's zero (a
//!   calibrated field varies by noise and passing disturbances, which no constant offset
//!   explains);
//! - **consistent**: the corrected norm's RMS deviation from `r` at most [`MAX_NORM_ERR`]
//!   of `r` (samples on two spheres, a magnet carried for part of the window, can have a
//!   centre that explains much of their variation and fits neither; on the simulated
//!   takes such fits deviate by 26-32 %, true ones by 1-3.5 %);
//! - **significant**: `|o|` at least [`MIN_OFFSET`] of `r`.
//!
//! The ellipsoid replaces the sphere only when, in addition, the samples spread further
//! ([`soft::SPREAD`]: five more unknowns need more directions), its matrix is within
//! [`soft::MAX_SCALE`] of the identity, and it explains most of what the sphere leaves
//! ([`soft::EXPLAINED`]); otherwise the sphere's result is used exactly as without it.
//!
//! The magnetometer step applies the correction in use; when it changes by more than
//! [`CHANGE`] of `r` (or the matrix by [`soft::CHANGE`]), the disturbance detector's
//! reference is dropped so that it re-learns the corrected field.

mod soft;

use crate::Real;
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

/// Largest field magnitude the fit takes, uT (magnetometer ranges end below 5000 uT).
const MAX_FIELD: f64 = 1e4;
/// Least time between two samples taken into the means, s.
pub(crate) const TAKE_T: f64 = 0.033;
/// Seconds between two solves of the normal equations.
pub(crate) const SOLVE_T: f64 = 0.25;
/// Smallest spread of the samples around their mean, as a fraction of the radius, in
/// every direction.
const SPREAD: f64 = 0.1;
/// Largest residual of the fit as a fraction of the uncorrected field's.
const EXPLAINED: f64 = 0.25;
/// Largest RMS deviation of the corrected norm from the radius, as a fraction of it.
const MAX_NORM_ERR: f64 = 0.1;
/// Smallest offset worth applying, as a fraction of the radius.
const MIN_OFFSET: f64 = 0.04;
/// Fraction of a take's field samples the offline passes need consistent with the final
/// fit to use it from the first sample on.
const WHOLE_TAKE: f64 = 0.9;
/// Relative norm tolerance of that consistency.
const WHOLE_TAKE_TOL: f64 = 0.1;
/// A change of the offset in use beyond this fraction of the radius resets the
/// disturbance detector's reference.
const CHANGE: f64 = 0.04;
/// An offset at least this fraction of the radius is large (the heading restarts when
/// the first correction is large).
const LARGE: f64 = 0.2;
/// Unknowns of the ellipsoid fit: `(2u, 1)` of the sphere, then the five soft-iron terms.
const N: usize = 9;
/// Entries of the upper triangle of the `N × N` normal matrix.
const NN: usize = N * (N + 1) / 2;

/// The correction the magnetometer step applies: `S (m − o)`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Correction<T: Real> {
    /// Hard-iron offset `o`, uT, sensor frame.
    pub offset: Vector3<T>,
    /// Soft-iron matrix `S` (symmetric, near the identity); `None` = identity.
    pub soft: Option<Matrix3<T>>,
    /// The radius of the fit, uT: the corrected field's norm.
    pub radius: T,
}

impl<T: Real> Correction<T> {
    /// The corrected field.
    #[inline(always)]
    pub fn apply(&self, m: &Vector3<T>) -> Vector3<T> {
        let u = m - self.offset;
        match &self.soft {
            Some(s) => s * u,
            None => u,
        }
    }

    /// `true` when the offset is at least [`LARGE`] of the radius: the uncorrected field's
    /// heading was wrong by tens of degrees.
    pub fn is_large(&self) -> bool {
        self.offset.norm() >= T::lit(LARGE) * self.radius
    }

    /// `true` when nothing is corrected.
    pub fn is_none(&self) -> bool {
        self.offset == Vector3::zeros() && self.soft.is_none()
    }

    /// Every value finite.
    pub fn is_finite(&self) -> bool {
        crate::sample::finite3(&self.offset)
            && self.soft.is_none_or(|s| s.iter().all(|v| v.finite()))
            && self.radius.finite()
    }

    /// Whether this differs from `other` enough to re-learn the field.
    fn differs(&self, other: &Self) -> bool {
        let id = Matrix3::identity();
        let (a, b) = (self.soft.unwrap_or(id), other.soft.unwrap_or(id));
        (self.offset - other.offset).norm() > T::lit(CHANGE) * self.radius || (a - b).abs().max() > T::lit(soft::CHANGE)
    }
}

/// State of the fit; `Copy`, fixed size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MagCal<T: Real> {
    /// Centring point (the first sample), uT.
    pub origin: Option<Vector3<T>>,
    /// Weighted means of `φφᵀ` (upper triangle, row-major), `φ = (2u, 1, u_x² − u_z²,
    /// u_y² − u_z², 2u_x u_y, 2u_x u_z, 2u_y u_z)`, `u = m − origin`.
    pub pp: [T; NN],
    /// Weighted mean of `φ y`, `y = |u|²`.
    pub py: [T; N],
    /// Weighted mean of `y²`.
    pub yy: T,
    /// Samples averaged so far (until the forgetting takes over).
    pub n: T,
    /// Time since the last solve, s.
    pub since: T,
    /// Time since the last sample taken into the means, s.
    pub gap: T,
    /// The correction in use (none until a fit passes the tests).
    pub in_use: Correction<T>,
}

impl<T: Real> Default for MagCal<T> {
    fn default() -> Self {
        Self {
            origin: None,
            pp: [T::zero(); NN],
            py: [T::zero(); N],
            yy: T::zero(),
            n: T::zero(),
            since: T::zero(),
            gap: T::zero(),
            in_use: Correction::default(),
        }
    }
}

/// Index of entry `(i, j)` of the upper triangle, row-major.
#[inline(always)]
const fn idx(i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    i * N - i * (i + 1) / 2 + j
}

impl<T: Real> MagCal<T> {
    /// Every value finite.
    pub fn is_finite(&self) -> bool {
        self.origin.is_none_or(|o| crate::sample::finite3(&o))
            && self.pp.iter().chain(&self.py).all(|v| v.finite())
            && self.yy.finite()
            && self.n.finite()
            && self.since.finite()
            && self.gap.finite()
            && self.in_use.is_finite()
    }

    /// Whether correction `c` fits a whole take: at least [`WHOLE_TAKE`] of its field
    /// samples within [`WHOLE_TAKE_TOL`] of the radius after the correction (a magnet
    /// carried for part of a take is a hard iron only while it is carried).
    pub fn fits_take(c: &Correction<T>, samples: &[crate::sample::Sample<T>]) -> bool {
        let (mut ok, mut n) = (0usize, 0usize);
        let r = c.radius;
        for m in samples.iter().filter_map(|s| s.mag).filter(crate::sample::finite3) {
            n += 1;
            if (c.apply(&m).norm() - r).abs() <= T::lit(WHOLE_TAKE_TOL) * r {
                ok += 1;
            }
        }
        n > 0 && ok as f64 >= WHOLE_TAKE * n as f64
    }

    /// Takes the field sample `m` (uT, finite), `dt` s after the previous one, into the
    /// means if [`TAKE_T`] has passed since the last one taken (the fit needs directions,
    /// not every sample: at most 30 per second, which keeps the ellipsoid's 55 running means at
    /// ~16 instructions per update at 100 Hz), with forgetting time constant
    /// `1 / inv_tau`; every [`SOLVE_T`] seconds solves the fit (the ellipsoid too with
    /// `soft_iron`). Returns `true` when the correction in use changed by more than
    /// [`CHANGE`] of the radius (or [`soft::CHANGE`] of the matrix).
    #[inline]
    pub fn update(&mut self, m: &Vector3<T>, inv_tau: T, soft_iron: bool, dt: T) -> bool {
        self.since += dt;
        let gap = self.gap + dt;
        if gap < T::lit(TAKE_T) {
            self.gap = gap;
            return false;
        }
        self.gap = T::zero();
        // No magnetometer reads beyond a few thousand uT: a larger sample is a glitch and
        // would swamp the means (and overflow their squares).
        let n2 = m.norm_squared();
        if !n2.finite() || n2 > T::lit(MAX_FIELD * MAX_FIELD) {
            return false;
        }
        let k_min = (gap * inv_tau).min(T::one());
        let origin = *self.origin.get_or_insert(*m);
        let u = m - origin;
        let y = u.norm_squared();
        let (x2, y2, z2) = (u.x * u.x, u.y * u.y, u.z * u.z);
        let phi = [
            u.x + u.x,
            u.y + u.y,
            u.z + u.z,
            T::one(),
            x2 - z2,
            y2 - z2,
            (u.x + u.x) * u.y,
            (u.x + u.x) * u.z,
            (u.y + u.y) * u.z,
        ];
        self.n += T::one();
        let k = (T::one() / self.n).max(k_min);
        let mut e = 0;
        for i in 0..N {
            for j in i..N {
                let v = &mut self.pp[e];
                *v += (phi[i] * phi[j] - *v) * k;
                e += 1;
            }
            self.py[i] += (phi[i] * y - self.py[i]) * k;
        }
        self.yy += (y * y - self.yy) * k;
        if self.since < T::lit(SOLVE_T) {
            return false;
        }
        self.since = T::zero();
        match self.fit(soft_iron) {
            Some(c) => {
                let changed = c.differs(&self.in_use);
                if changed {
                    self.in_use = c;
                }
                changed
            }
            None => false,
        }
    }

    /// The correction the current normal equations give, if the fit passes the tests of
    /// the module docs (the ellipsoid's too with `soft_iron`).
    fn fit(&self, soft_iron: bool) -> Option<Correction<T>> {
        let origin = self.origin?;
        let a = Matrix4::from_fn(|i, j| self.pp[idx(i, j)]);
        let b = Vector4::from_fn(|i, _| self.py[i]);
        let theta = a.cholesky()?.solve(&b);
        let o = Vector3::new(theta[0], theta[1], theta[2]);
        let r2 = theta[3] + o.norm_squared();
        if !(r2.finite() && r2 > T::zero()) {
            return None;
        }
        let r = r2.sqrt();
        // Covariance of u: E[φφᵀ] holds 4 E[uuᵀ] and 2 E[u].
        let mean = Vector3::new(a[(0, 3)], a[(1, 3)], a[(2, 3)]) * T::lit(0.5);
        // A plausible radius: within a factor of two of the RMS field norm (samples that
        // have hardly moved fit any small sphere through them).
        let ms = b[3] + T::lit(2.0) * origin.dot(&mean) + origin.norm_squared();
        if !(ms > T::zero() && r2 * T::lit(4.0) >= ms && r2 <= ms * T::lit(4.0)) {
            return None;
        }
        let cov = Matrix3::from_fn(|i, j| a[(i, j)] * T::lit(0.25)) - mean * mean.transpose();
        let spread = T::lit(SPREAD) * r;
        (cov - Matrix3::identity() * (spread * spread)).cholesky()?;
        // Residual of the fit against that of the uncorrected field (the sphere about the
        // sensor's zero, `o = −origin` in the centred coordinates, best `c`).
        let res = |t: &Vector4<T>| self.yy - T::lit(2.0) * t.dot(&b) + t.dot(&(a * t));
        let mut t0 = Vector4::new(-origin.x, -origin.y, -origin.z, T::zero());
        t0[3] = b[3] - (a[(3, 0)] * t0[0] + a[(3, 1)] * t0[1] + a[(3, 2)] * t0[2]);
        let (fit, none) = (res(&theta), res(&t0));
        if !(none > T::zero() && fit <= T::lit(EXPLAINED) * none) {
            return None;
        }
        // `|u|² − φᵀθ = |u − o|² − r² ≈ 2r (|u − o| − r)`: the residual's root over `2r²`
        // is the relative RMS deviation of the corrected norm.
        let err = T::lit(MAX_NORM_ERR) * T::lit(2.0) * r2;
        let consistent = fit <= err * err; // false for NaN
        if !consistent {
            return None;
        }
        if soft_iron {
            let s = soft::Fit { pp: &self.pp, py: &self.py, yy: self.yy, origin, sphere_res: fit, cov: &cov, ms };
            if let Some(c) = s.solve() {
                return Some(c);
            }
        }
        let offset = origin + o;
        (offset.norm() >= T::lit(MIN_OFFSET) * r && crate::sample::finite3(&offset)).then_some(Correction {
            offset,
            soft: None,
            radius: r,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// A field of 50 uT seen by a sensor turning about a tumbling axis, plus `offset`.
    fn run(offset: Vector3<f64>, axes: usize, seconds: f64) -> MagCal<f64> {
        run_soft(Matrix3::identity(), offset, axes, seconds, true)
    }

    /// The same through the soft-iron matrix `a`: `m = a h_s + offset`.
    fn run_soft(a: Matrix3<f64>, offset: Vector3<f64>, axes: usize, seconds: f64, soft: bool) -> MagCal<f64> {
        let h = Vector3::new(0.0, 20.0, -45.8);
        let dt = 0.01;
        let mut hi = MagCal::default();
        let mut q = UnitQuaternion::identity();
        for i in 0..(seconds / dt) as usize {
            let t = i as f64 * dt;
            let w = match axes {
                1 => Vector3::new(0.0, 0.0, 1.0),
                _ => Vector3::new((0.7 * t).sin(), (0.3 * t).cos(), 0.5),
            };
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let m = a * q.inverse_transform_vector(&h) + offset;
            hi.update(&m, 1.0 / 120.0, soft, dt);
        }
        hi
    }

    #[test]
    fn finds_a_hard_iron_offset_from_rotation() {
        let o = Vector3::new(12.0, -7.0, 15.0);
        let hi = run(o, 3, 60.0);
        assert!((hi.in_use.offset - o).norm() < 0.05, "{:?}", hi.in_use.offset);
    }

    #[test]
    fn no_offset_without_rotation_about_several_axes_or_without_offset() {
        // One axis of rotation: the offset along it is not observed.
        assert_eq!(run(Vector3::new(12.0, -7.0, 15.0), 1, 60.0).in_use, Correction::default());
        // A calibrated field: nothing to apply.
        assert_eq!(run(Vector3::zeros(), 3, 60.0).in_use, Correction::default());
    }

    /// Scale errors of 6 % and cross-axis terms of 3 %: the ellipsoid finds the offset and
    /// a matrix that undoes `a` up to the scale (`S a` a multiple of the identity), which
    /// makes every corrected sample the same length; without `soft` the sphere's offset.
    #[test]
    fn finds_soft_iron_with_the_offset() {
        let a = Matrix3::new(1.06, 0.03, -0.02, 0.03, 0.95, 0.01, -0.02, 0.01, 1.0);
        let o = Vector3::new(12.0, -7.0, 15.0);
        let hi = run_soft(a, o, 3, 60.0, true);
        let s = hi.in_use.soft.expect("soft iron found");
        assert!((hi.in_use.offset - o).norm() < 0.05, "{:?}", hi.in_use.offset);
        let sa = s * a;
        let scale = sa.trace() / 3.0;
        assert!((sa / scale - Matrix3::identity()).abs().max() < 2e-3, "{sa}");
        assert!((hi.in_use.radius - 50.0 * scale).abs() < 0.05, "{}", hi.in_use.radius);
        // Without the soft-iron fit: the sphere, an offset only.
        let sphere = run_soft(a, o, 3, 60.0, false);
        assert!(sphere.in_use.soft.is_none() && (sphere.in_use.offset - o).norm() < 1.5);
        // A calibrated field with a sphere's samples: no matrix.
        assert!(run(o, 3, 60.0).in_use.soft.is_none());
    }

    /// One axis of rotation (a circle of samples) determines no ellipsoid: nothing applied.
    #[test]
    fn no_soft_iron_from_one_axis_of_rotation() {
        let a = Matrix3::new(1.06, 0.03, -0.02, 0.03, 0.95, 0.01, -0.02, 0.01, 1.0);
        assert_eq!(run_soft(a, Vector3::new(12.0, -7.0, 15.0), 1, 60.0, true).in_use, Correction::default());
    }

    #[test]
    fn f32_agrees() {
        let h = Vector3::new(0.0f32, 20.0, -45.8);
        let o = Vector3::new(12.0f32, -7.0, 15.0);
        let dt = 0.01f32;
        let mut hi = MagCal::<f32>::default();
        let mut q = UnitQuaternion::<f32>::identity();
        for i in 0..6000 {
            let t = i as f32 * dt;
            let w = Vector3::new((0.7 * t).sin(), (0.3 * t).cos(), 0.5);
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            hi.update(&(q.inverse_transform_vector(&h) + o), 1.0 / 120.0, true, dt);
        }
        assert!((hi.in_use.offset - o).norm() < 0.2, "{:?}", hi.in_use.offset);
    }
}
