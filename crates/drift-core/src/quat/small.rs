//! Small-angle forms of the quaternion operations the adaptive filter runs per sample: each
//! replaces a transcendental call by its Taylor series where the angle is small (error below
//! 1e-13 in f64), and is tested against the exact form.

use crate::Real;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The rotation about the vertical by `a` rad.
#[inline(always)]
pub(crate) fn rot_z<T: Real>(a: T) -> UnitQuaternion<T> {
    let (s, c) = (a * T::lit(0.5)).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(c, T::zero(), T::zero(), s))
}

/// Wraps an angle into (-π, π].
#[inline(always)]
pub(crate) fn wrap<T: Real>(a: T) -> T {
    let pi = T::pi();
    if a > pi {
        a - T::two_pi()
    } else if a <= -pi {
        a + T::two_pi()
    } else {
        a
    }
}

/// The exact gyroscope step q ⊗ exp(½ ω Δt); the series form of sin/cos for small angles
/// (error below 1e-13 for half-angles under 0.03 rad) avoids two transcendental calls.
#[inline(always)]
pub(crate) fn integrate_small<T: Real>(q: &UnitQuaternion<T>, w: &Vector3<T>, dt: T) -> Option<UnitQuaternion<T>> {
    let h = T::lit(0.5) * dt;
    let t2 = w.norm_squared() * h * h; // (half angle)^2
    if t2 < T::lit(9e-4) {
        let c = T::one() - t2 * (T::lit(0.5) - t2 * T::lit(1.0 / 24.0));
        let k = h * (T::one() - t2 * (T::lit(1.0 / 6.0) - t2 * T::lit(1.0 / 120.0)));
        let dq = Quaternion::new(c, w.x * k, w.y * k, w.z * k);
        super::normalize(qmul(q.quaternion(), &dq))
    } else {
        super::integrate_exact(q, w, dt)
    }
}

/// exp(½ e) for a rotation vector `e` (rad): the series form for small angles (error below
/// 1e-13 under 0.03 rad), nalgebra's exact form otherwise.
#[inline(always)]
pub(crate) fn exp_small<T: Real>(e: &Vector3<T>) -> UnitQuaternion<T> {
    let t2 = e.norm_squared() * T::lit(0.25); // (half angle)^2
    if t2 < T::lit(9e-4) {
        let c = T::one() - t2 * (T::lit(0.5) - t2 * T::lit(1.0 / 24.0));
        let k = T::lit(0.5) * (T::one() - t2 * (T::lit(1.0 / 6.0) - t2 * T::lit(1.0 / 120.0)));
        UnitQuaternion::new_unchecked(Quaternion::new(c, e.x * k, e.y * k, e.z * k))
    } else {
        UnitQuaternion::from_scaled_axis(*e)
    }
}

/// The first two rows of the rotation matrix of `q` (sensor → earth): the earth x and y
/// axes expressed in the sensor frame.
#[inline(always)]
pub(crate) fn rows_xy<T: Real>(q: &UnitQuaternion<T>) -> (Vector3<T>, Vector3<T>) {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let two = T::lit(2.0);
    (
        Vector3::new(T::one() - two * (y * y + z * z), two * (x * y - w * z), two * (x * z + w * y)),
        Vector3::new(two * (x * y + w * z), T::one() - two * (x * x + z * z), two * (y * z - w * x)),
    )
}

/// The third row of the rotation matrix of `q` (sensor → earth): the earth z axis (up)
/// expressed in the sensor frame.
#[inline(always)]
pub(crate) fn row_z<T: Real>(q: &UnitQuaternion<T>) -> Vector3<T> {
    let (w, x, y, z) = (q.w, q.i, q.j, q.k);
    let two = T::lit(2.0);
    Vector3::new(two * (x * z - w * y), two * (y * z + w * x), T::one() - two * (x * x + y * y))
}

/// The smallest rotation taking the unit vector `v` to the vertical, as a rotation vector
/// (earth frame, horizontal). VQF 2023 §3.2, the inclination correction quaternion.
#[inline(always)]
pub(crate) fn tilt_to_vertical<T: Real>(v: &Vector3<T>) -> Vector3<T> {
    // axis v × z = (v.y, -v.x, 0); angle atan2(s, v.z), s = |v × z|.
    let s2 = v.x * v.x + v.y * v.y;
    if v.z > T::zero() && s2 < T::lit(0.01) * v.z * v.z && s2 >= T::lit(1e-24) {
        // The small angle of a running filter: angle / s = atan(t)/t / v.z for t = s / v.z,
        // by atan2_small's series in u = t² (no square root, one division).
        let inv = T::one() / v.z;
        let u = s2 * inv * inv;
        return Vector3::new(v.y, -v.x, T::zero()) * ((T::one() + u * atan_series(u)) * inv);
    }
    let s = s2.sqrt();
    if s < T::lit(1e-12) {
        return if v.z >= T::zero() { Vector3::zeros() } else { Vector3::new(T::pi(), T::zero(), T::zero()) };
    }
    let ang = atan2_small(s, v.z);
    Vector3::new(v.y, -v.x, T::zero()) * (ang / s)
}

/// `(atan(t) − t) / t³` as a series in `u = t²` (k = 1..7 of atan(t) = Σ (-1)^k t^(2k+1) /
/// (2k+1)), for `u < 0.01`.
#[inline(always)]
fn atan_series<T: Real>(u: T) -> T {
    let mut p = T::lit(-1.0 / 15.0);
    p = T::lit(1.0 / 13.0) + u * p;
    p = T::lit(-1.0 / 11.0) + u * p;
    p = T::lit(1.0 / 9.0) + u * p;
    p = T::lit(-1.0 / 7.0) + u * p;
    p = T::lit(1.0 / 5.0) + u * p;
    T::lit(-1.0 / 3.0) + u * p
}

/// `atan2(y, x)`; for the small angles of a running filter (`x > 0`, `|y| < 0.1 x`) the
/// Taylor series atan(t) = Σ (-1)^k t^(2k+1) / (2k+1), k = 0..7, of t = y / x (truncation
/// below 1e-17 relative), otherwise [`crate::trig::atan2`] (inlined, one ulp of libm's).
#[inline(always)]
pub(crate) fn atan2_small<T: Real>(y: T, x: T) -> T {
    if x > T::zero() && y.abs() < T::lit(0.1) * x {
        let t = y / x;
        let u = t * t;
        t + t * u * atan_series(u)
    } else {
        crate::trig::atan2(y, x)
    }
}

/// `q ⊗ R_z(d)` for a rotation `q` about the vertical, `R_z(d)` by the series form for
/// small `d` (error below 1e-13 for half-angles under 0.03 rad), renormalised; negated when
/// `flip` (the angle was wrapped by 2π, so that the result equals `rot_z` of the wrapped
/// angle). Replaces the sin/cos of the full heading angle per magnetometer step.
#[inline(always)]
pub(crate) fn rot_z_step<T: Real>(q: &UnitQuaternion<T>, d: T, flip: bool) -> UnitQuaternion<T> {
    let h = d * T::lit(0.5);
    let h2 = h * h;
    let (s, c) = if h2 < T::lit(9e-4) {
        (
            h * (T::one() - h2 * (T::lit(1.0 / 6.0) - h2 * T::lit(1.0 / 120.0))),
            T::one() - h2 * (T::lit(0.5) - h2 * T::lit(1.0 / 24.0)),
        )
    } else {
        h.sin_cos()
    };
    let w = q.w * c - q.k * s;
    let z = q.w * s + q.k * c;
    let n = (w * w + z * z).sqrt();
    let inv = if flip { -T::one() / n } else { T::one() / n };
    UnitQuaternion::new_unchecked(Quaternion::new(w * inv, T::zero(), T::zero(), z * inv))
}

/// `q / |q|` by one reciprocal (rounding differs from `new_normalize`'s four divisions).
#[inline(always)]
pub(crate) fn renormalize<T: Real>(q: UnitQuaternion<T>) -> UnitQuaternion<T> {
    let q = q.into_inner();
    let inv = T::one() / (q.w * q.w + q.i * q.i + q.j * q.j + q.k * q.k).sqrt();
    UnitQuaternion::new_unchecked(Quaternion::new(q.w * inv, q.i * inv, q.j * inv, q.k * inv))
}

/// `a ⊗ b`, bit for bit nalgebra's `Quaternion * Quaternion` (the same products in the
/// same order), always inlined: in a binary with many filters the operator is compiled as a
/// call, and the filter's chain of products then waits on memory round trips.
#[inline(always)]
pub(crate) fn qmul<T: Real>(a: &Quaternion<T>, b: &Quaternion<T>) -> Quaternion<T> {
    let (a0, a1, a2, a3) = (a.i, a.j, a.k, a.w);
    let (b0, b1, b2, b3) = (b.i, b.j, b.k, b.w);
    Quaternion::new(
        a3 * b3 - a0 * b0 - a1 * b1 - a2 * b2,
        a3 * b0 + a0 * b3 + a1 * b2 - a2 * b1,
        a3 * b1 - a0 * b2 + a1 * b3 + a2 * b0,
        a3 * b2 + a0 * b1 - a1 * b0 + a2 * b3,
    )
}

/// `a ⊗ b` of two rotations ([`qmul`]).
#[inline(always)]
pub(crate) fn umul<T: Real>(a: &UnitQuaternion<T>, b: &UnitQuaternion<T>) -> UnitQuaternion<T> {
    UnitQuaternion::new_unchecked(qmul(a.quaternion(), b.quaternion()))
}

/// `q v q*`, bit for bit nalgebra's `UnitQuaternion * Vector3` (`t = 2 u × v`,
/// `v + w t + u × t`, summed in its order), always inlined ([`qmul`]).
#[inline(always)]
pub(crate) fn rotate<T: Real>(q: &UnitQuaternion<T>, v: &Vector3<T>) -> Vector3<T> {
    let u = q.quaternion().vector();
    let cross = |a: &Vector3<T>, b: &Vector3<T>| {
        Vector3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
    };
    let u = Vector3::new(u[0], u[1], u[2]);
    let two = T::lit(2.0);
    let t = cross(&u, v);
    let t = Vector3::new(t.x * two, t.y * two, t.z * two);
    let c = cross(&u, &t);
    let w = q.w;
    Vector3::new(t.x * w + c.x + v.x, t.y * w + c.y + v.y, t.z * w + c.z + v.z)
}

/// `R_z ⊗ q` for a rotation `r = (w, 0, 0, z)` about the vertical (hand-written product).
#[inline(always)]
pub(crate) fn mul_z<T: Real>(r: &UnitQuaternion<T>, q: &UnitQuaternion<T>) -> UnitQuaternion<T> {
    let (a, b) = (r.w, r.k);
    UnitQuaternion::new_unchecked(Quaternion::new(
        a * q.w - b * q.k,
        a * q.i - b * q.j,
        a * q.j + b * q.i,
        a * q.k + b * q.w,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inlined_products_are_nalgebras_bit_for_bit() {
        // A deterministic spread of rotations and vectors (f64 and f32).
        let mut x = 0.123_456_789f64;
        let mut next = || {
            x = (x * 3.917 + 0.311).fract();
            x * 4.0 - 2.0
        };
        for _ in 0..2000 {
            let a = UnitQuaternion::from_quaternion(Quaternion::new(next(), next(), next(), next()));
            let b = UnitQuaternion::from_quaternion(Quaternion::new(next(), next(), next(), next()));
            let v = Vector3::new(next() * 10.0, next(), next() * 100.0);
            assert_eq!(umul(&a, &b), a * b);
            assert_eq!(rotate(&a, &v), a * v);
            let (a32, v32) = (a.cast::<f32>(), v.cast::<f32>());
            assert_eq!(umul(&a32, &b.cast::<f32>()), a32 * b.cast::<f32>());
            assert_eq!(rotate(&a32, &v32), a32 * v32);
        }
    }

    #[test]
    fn atan2_small_matches_atan2() {
        for &(y, x) in &[(0.0f64, 1.0), (1e-9, 2.0), (0.05, 1.0), (-0.099, 1.0), (0.3, 1.0), (1.0, -1.0), (-2.0, -0.5)]
        {
            let (a, b) = (atan2_small(y, x), y.atan2(x));
            assert!((a - b).abs() <= 1e-16 * (1.0 + b.abs()) * 4.0, "{y} {x}: {a} {b}");
        }
        let (a, b) = (atan2_small(0.09f32, 1.0), 0.09f32.atan2(1.0));
        assert!((a - b).abs() < 1e-7, "{a} {b}");
    }

    #[test]
    fn rot_z_step_tracks_rot_z() {
        // Small steps, a large step and a wrap past π all agree with rot_z of the angle.
        let mut q = rot_z(3.0f64);
        let mut delta = 3.0f64;
        for &d in &[0.001, 0.01, 0.2, -0.05, 0.1, 0.1, 0.1, 0.1] {
            let sum = delta + d;
            delta = wrap(sum);
            q = rot_z_step(&q, d, delta != sum);
            let r = rot_z(delta);
            assert!((q.w - r.w).abs() < 1e-14 && (q.k - r.k).abs() < 1e-14, "{delta}: {q:?} {r:?}");
        }
        assert!(delta < 0.0, "wrapped");
    }

    #[test]
    fn rot_z_is_the_axis_angle_rotation() {
        for a in [-3.0f64, -0.4, 0.0, 1e-6, 0.7, 3.1] {
            let want = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
            assert!(rot_z(a).angle_to(&want) < 1e-14, "{a}");
        }
    }

    #[test]
    fn wrap_into_half_open_interval() {
        use core::f64::consts::PI;
        assert_eq!(wrap(0.5f64), 0.5);
        assert!((wrap(PI + 0.1) - (-PI + 0.1)).abs() < 1e-15);
        assert!((wrap(-PI - 0.1) - (PI - 0.1)).abs() < 1e-15);
        assert_eq!(wrap(PI), PI);
        assert!((wrap(-PI) - PI).abs() < 1e-15);
    }

    #[test]
    fn integrate_small_is_the_exponential_map() {
        // Below and above the series switch (half-angle² < 9e-4): the exact q ⊗ exp(½ ω Δt).
        let q = UnitQuaternion::from_euler_angles(0.3f64, -0.2, 1.1);
        for (w, dt) in [
            (Vector3::new(0.1, -0.2, 0.3), 0.01),
            (Vector3::new(5.0, 1.0, -3.0), 0.01),
            (Vector3::new(20.0, -10.0, 4.0), 0.01),
            (Vector3::zeros(), 0.01),
        ] {
            let want = q * UnitQuaternion::from_scaled_axis(w * dt);
            let got = integrate_small(&q, &w, dt).unwrap();
            assert!(got.angle_to(&want) < 1e-13, "{w:?}");
        }
        assert!(integrate_small(&q, &Vector3::new(f64::NAN, 0.0, 0.0), 0.01).is_none());
    }

    #[test]
    fn exp_small_is_from_scaled_axis() {
        for e in [Vector3::new(0.01f64, -0.02, 0.005), Vector3::new(0.04, 0.0, 0.03), Vector3::new(1.0, -2.0, 0.5)] {
            let want = UnitQuaternion::from_scaled_axis(e);
            assert!(exp_small(&e).angle_to(&want) < 1e-13, "{e:?}");
        }
        assert_eq!(exp_small(&Vector3::<f64>::zeros()), UnitQuaternion::identity());
    }

    #[test]
    fn rows_xy_are_the_rotation_matrix_rows() {
        let q = UnitQuaternion::from_euler_angles(0.4f64, -1.2, 2.5);
        let m = q.to_rotation_matrix().into_inner();
        let (r0, r1) = rows_xy(&q);
        assert!((r0 - m.row(0).transpose()).norm() < 1e-15);
        assert!((r1 - m.row(1).transpose()).norm() < 1e-15);
    }

    #[test]
    fn tilt_to_vertical_takes_v_to_up() {
        let up = Vector3::z();
        for v in [Vector3::new(0.1f64, -0.05, 1.0), Vector3::new(1.0, 2.0, -0.5), Vector3::new(0.0, 0.0, 1.0)] {
            let v = v.normalize();
            let e = tilt_to_vertical(&v);
            assert_eq!(e.z, 0.0, "horizontal axis");
            let r = UnitQuaternion::from_scaled_axis(e) * v;
            assert!((r - up).norm() < 1e-14, "{v:?} -> {r:?}");
        }
        // Upside down: half a turn about x.
        let e = tilt_to_vertical(&Vector3::new(0.0f64, 0.0, -1.0));
        assert!((UnitQuaternion::from_scaled_axis(e) * Vector3::new(0.0, 0.0, -1.0) - up).norm() < 1e-14);
    }

    #[test]
    fn renormalize_and_mul_z_are_exact() {
        let q = UnitQuaternion::from_euler_angles(0.4f64, -1.2, 2.5);
        let scaled = UnitQuaternion::new_unchecked(q.into_inner() * 1.001);
        assert!((renormalize(scaled).into_inner() - q.into_inner()).norm() < 1e-15);
        let r = rot_z(0.8f64);
        assert!((mul_z(&r, &q).into_inner() - (r * q).into_inner()).norm() < 1e-15);
    }
}
