//! The ellipsoid (hard- and soft-iron) fit: the linear least-squares problem of the
//! sphere with five more unknowns, and the symmetric matrix that turns the ellipsoid back
//! into a sphere.
//!
//! A field `m = A h + o` lies on the ellipsoid `(m − o)ᵀ Q (m − o) = k`, `Q ∝ (A Aᵀ)⁻¹`.
//! With `u = m − origin` and `Q = I − P`, `P` symmetric and traceless (`trace Q = 3` fixes
//! the scale that the field's unknown strength leaves free), the quadric is linear in its
//! unknowns:
//!
//! `|u|² = uᵀ P u + 2 t·u + c`
//!
//! with `uᵀ P u = p₁(u_x² − u_z²) + p₂(u_y² − u_z²) + 2p₃ u_x u_y + 2p₄ u_x u_z +
//! 2p₅ u_y u_z`: the regressor of the sphere (`P = 0`) with five more columns (the
//! traceless parametrisation of Y. Petrov's ellipsoid fit; the linear algebraic fit of
//! Q. Li and J. G. Griffiths, "Least squares ellipsoid specific fitting", GMP 2004, with
//! the scale fixed by the trace instead of a quadratic constraint). The centre is
//! `u₀ = Q⁻¹ t`, the squared radius `k = c + t·u₀`, and the correction `S = Q^{1/2}`, the
//! symmetric square root: `|S (u − u₀)|² = k`. `A` itself is known only up to a rotation;
//! the symmetric root is the one that turns the field least (an `S` from a Cholesky
//! factor would turn the heading by the size of the cross-axis terms).

use super::{Correction, N, NN};
use crate::Real;
use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, SymmetricEigen, Vector3};

/// Smallest spread of the samples around their mean, as a fraction of the radius, in
/// every direction (a full rotation gives `1/√3 ≈ 0.58`; the five more unknowns need the
/// samples around most of the ellipsoid).
pub(super) const SPREAD: f64 = 0.25;
/// Largest residual of the ellipsoid as a fraction of the sphere's (a calibrated field's
/// residual is noise, which the ellipsoid explains no better than the sphere).
pub(super) const EXPLAINED: f64 = 0.3;
/// Largest scale of the correction along any axis (and smallest `1 / MAX_SCALE`).
pub(super) const MAX_SCALE: f64 = 1.25;
/// Smallest departure of `S` from the identity worth applying (largest entry of `S − I`).
const MIN_SOFT: f64 = 0.005;
/// A change of the matrix in use beyond this (largest entry) re-learns the field.
pub(super) const CHANGE: f64 = 0.01;

/// The normal equations of the ellipsoid and what the sphere's solve found.
pub(super) struct Fit<'a, T: Real> {
    /// Weighted means of `φφᵀ` (upper triangle, row-major).
    pub pp: &'a [T; NN],
    /// Weighted means of `φ y`.
    pub py: &'a [T; N],
    /// Weighted mean of `y²`.
    pub yy: T,
    /// Centring point, uT.
    pub origin: Vector3<T>,
    /// The sphere's residual (mean square of `y − φᵀθ`).
    pub sphere_res: T,
    /// Covariance of the samples, uT².
    pub cov: &'a Matrix3<T>,
    /// Mean square field norm, uT².
    pub ms: T,
}

impl<T: Real> Fit<'_, T> {
    /// The hard- and soft-iron correction, if the ellipsoid passes its tests (module docs
    /// of `magcal`).
    pub fn solve(&self) -> Option<Correction<T>> {
        let a = SMatrix::<T, N, N>::from_fn(|i, j| self.pp[super::idx(i, j)]);
        let b = SVector::<T, N>::from_fn(|i, _| self.py[i]);
        let theta = Cholesky::new(a)?.solve(&b);
        let res = self.yy - T::lit(2.0) * theta.dot(&b) + theta.dot(&(a * theta));
        if !(res.finite() && res <= T::lit(EXPLAINED) * self.sphere_res) {
            return None;
        }
        let (p1, p2, p3, p4, p5) = (theta[4], theta[5], theta[6], theta[7], theta[8]);
        let p = Matrix3::new(p1, p3, p4, p3, p2, p5, p4, p5, -p1 - p2);
        let q = Matrix3::identity() - p;
        let eig = SymmetricEigen::try_new(q, T::default_epsilon(), 64)?;
        let (lo, hi) = (T::lit(1.0 / (MAX_SCALE * MAX_SCALE)), T::lit(MAX_SCALE * MAX_SCALE));
        if !eig.eigenvalues.iter().all(|&l| l.finite() && l >= lo && l <= hi) {
            return None;
        }
        let roots = eig.eigenvalues.map(|l| l.sqrt());
        let v = eig.eigenvectors;
        let s = v * Matrix3::from_diagonal(&roots) * v.transpose();
        let t = Vector3::new(theta[0], theta[1], theta[2]);
        let u0 = q.cholesky()?.solve(&t);
        let k = theta[3] + t.dot(&u0);
        if !(k.finite() && k > T::zero() && k * T::lit(4.0) >= self.ms && k <= self.ms * T::lit(4.0)) {
            return None;
        }
        let r = k.sqrt();
        let spread = T::lit(SPREAD) * r;
        (self.cov - Matrix3::identity() * (spread * spread)).cholesky()?;
        if (s - Matrix3::identity()).abs().max() < T::lit(MIN_SOFT) {
            return None;
        }
        let offset = self.origin + u0;
        (crate::sample::finite3(&offset) && s.iter().all(|v| v.finite())).then_some(Correction {
            offset,
            soft: Some(s),
            radius: r,
        })
    }
}
