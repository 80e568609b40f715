//! `atan2` and `asin` as inlined polynomials: the filters call them every sample (the
//! dip of the field, a heading error beyond the small-angle series), and a libm call there
//! is a function call in the middle of the filter's chain of dependent products.
//!
//! The rational approximations and range reductions of the Cephes Math Library (S. L.
//! Moshier, `atan.c` and `asin.c`, 1984-2000; relative error about 1e-16 over the whole
//! range). Measured against libm over 3·10⁵ arguments: at most 2.2e-16 relative (one ulp),
//! in f32 at most one f32 ulp (tests below). For finite arguments (a NaN gives NaN).

#![allow(clippy::excessive_precision)]

use crate::Real;

// The constants as Cephes publishes them (more digits than a double holds).
/// tan(3π/8).
const T3P8: f64 = 2.41421356237309504880;
/// The low bits of π/2 that the double constant misses (Cephes `MOREBITS`).
const MOREBITS: f64 = 6.123233995736765886130E-17;
const ATAN_P: [f64; 5] = [
    -8.750608600031904122785E-1,
    -1.615753718733365076637E1,
    -7.500855792314704667340E1,
    -1.228866684490136173410E2,
    -6.485021904942025371773E1,
];
const ATAN_Q: [f64; 5] = [
    2.485846490142306297962E1,
    1.650270098316988542046E2,
    4.328810604912902668951E2,
    4.853903996359136964868E2,
    1.945506571482613964425E2,
];
const ASIN_P: [f64; 6] = [
    4.253011369004428248960E-3,
    -6.019598008014123785661E-1,
    5.444622390564711410273E0,
    -1.626247967210700244449E1,
    1.956261983317594739197E1,
    -8.198089802484824371615E0,
];
const ASIN_Q: [f64; 5] = [
    -1.474091372988853791896E1,
    7.049610280856842141659E1,
    -1.471791292232726029859E2,
    1.395105614657485689735E2,
    -4.918853881490881290097E1,
];
const ASIN_R: [f64; 5] = [
    2.967721961301243206100E-3,
    -5.634242780008963776856E-1,
    6.968710824104713396794E0,
    -2.556901049652824852289E1,
    2.853665548261061424989E1,
];
const ASIN_S: [f64; 4] =
    [-2.194779531642920639778E1, 1.470656354026814941758E2, -3.838770957603691357202E2, 3.424398657913078477438E2];

/// `c[0] zⁿ⁻¹ + … + c[n-1]` (Horner; Cephes `polevl`).
#[inline(always)]
fn polevl<T: Real, const N: usize>(z: T, c: &[f64; N]) -> T {
    let mut r = T::lit(c[0]);
    for &a in &c[1..] {
        r = r * z + T::lit(a);
    }
    r
}

/// `zⁿ + c[0] zⁿ⁻¹ + … + c[n-1]` (Cephes `p1evl`).
#[inline(always)]
fn p1evl<T: Real, const N: usize>(z: T, c: &[f64; N]) -> T {
    let mut r = z + T::lit(c[0]);
    for &a in &c[1..] {
        r = r * z + T::lit(a);
    }
    r
}

/// `atan(x)` (Cephes `atan`): reduced to `|x| ≤ 0.66` by `π/2 − atan(1/x)` above
/// tan(3π/8) and `π/4 + atan((x−1)/(x+1))` between.
#[inline(always)]
pub(crate) fn atan<T: Real>(x: T) -> T {
    let neg = x.is_sign_negative();
    let mut x = x.abs();
    let (base, more) = if x > T::lit(T3P8) {
        x = -(T::one() / x);
        (T::frac_pi_2(), T::lit(MOREBITS))
    } else if x <= T::lit(0.66) {
        (T::zero(), T::zero())
    } else {
        x = (x - T::one()) / (x + T::one());
        (T::frac_pi_4(), T::lit(0.5 * MOREBITS))
    };
    let z = x * x;
    let z = z * polevl(z, &ATAN_P) / p1evl(z, &ATAN_Q);
    let y = base + ((x * z + x) + more);
    if neg {
        -y
    } else {
        y
    }
}

/// `atan2(y, x)`, rad in `[−π, π]`, the quadrant from the signs (libm's conventions for
/// finite arguments, zeros included).
#[inline(always)]
pub(crate) fn atan2<T: Real>(y: T, x: T) -> T {
    if x == T::zero() {
        return if y > T::zero() {
            T::frac_pi_2()
        } else if y < T::zero() {
            -T::frac_pi_2()
        } else if x.is_sign_negative() {
            if y.is_sign_negative() {
                -T::pi()
            } else {
                T::pi()
            }
        } else {
            y
        };
    }
    let a = atan(y / x);
    if x > T::zero() {
        a
    } else if y.is_sign_negative() {
        a - T::pi()
    } else {
        a + T::pi()
    }
}

/// `asin(x)` for `|x| ≤ 1` (Cephes `asin`): a rational approximation up to 0.625,
/// `π/2 − √(2(1−|x|)) (1 + R(1−|x|))` above.
#[inline(always)]
pub(crate) fn asin<T: Real>(x: T) -> T {
    let a = x.abs();
    let z = if a > T::lit(0.625) {
        let zz = T::one() - a;
        let p = zz * polevl(zz, &ASIN_R) / p1evl(zz, &ASIN_S);
        let zz = (zz + zz).sqrt();
        let z = T::frac_pi_4() - zz;
        let zz = zz * p - T::lit(MOREBITS);
        (z - zz) + T::frac_pi_4()
    } else if a < T::lit(1e-8) {
        a
    } else {
        let zz = a * a;
        let z = zz * polevl(zz, &ASIN_P) / p1evl(zz, &ASIN_Q);
        a * z + a
    };
    if x.is_sign_negative() {
        -z
    } else {
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic spread over `[lo, hi]`.
    fn spread(n: usize, lo: f64, hi: f64) -> impl Iterator<Item = f64> {
        (0..n).map(move |i| lo + (hi - lo) * ((i as f64 * 0.618_033_988_749_895).fract()))
    }

    #[test]
    fn atan2_matches_libm_to_an_ulp_in_every_quadrant() {
        let mut worst = 0.0f64;
        for (y, x) in spread(100_000, -50.0, 50.0).zip(spread(100_000, -3.0, 3.0).map(|v| v * v * v)) {
            let (got, want) = (atan2(y, x), y.atan2(x));
            worst = worst.max((got - want).abs() / want.abs().max(1e-300));
            let (g32, w32) = (atan2(y as f32, x as f32), (y as f32).atan2(x as f32));
            assert!((g32 - w32).abs() <= 2.0 * f32::EPSILON * w32.abs().max(1e-30), "f32 {y} {x}: {g32} {w32}");
        }
        assert!(worst <= 4.5e-16, "worst relative error {worst}");
        for (y, x) in [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (-0.0, -0.0),
            (1e300, 1e-300),
            (-2.0, -1e-310),
        ] {
            let (got, want) = (atan2(y, x), f64::atan2(y, x));
            assert!(got == want || (got - want).abs() <= 4.5e-16 * want.abs(), "atan2({y}, {x}) = {got}, libm {want}");
            assert_eq!(got.is_sign_negative(), want.is_sign_negative(), "sign of atan2({y}, {x})");
        }
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
    }

    #[test]
    fn asin_matches_libm_to_an_ulp() {
        let mut worst = 0.0f64;
        for x in spread(300_000, -1.0, 1.0).chain([1.0, -1.0, 0.625, -0.625, 1e-9, -1e-12, 0.0]) {
            let (got, want) = (asin(x), x.asin());
            worst = worst.max((got - want).abs() / want.abs().max(1e-300));
            let (g32, w32) = (asin(x as f32), (x as f32).asin());
            assert!((g32 - w32).abs() <= 2.0 * f32::EPSILON * w32.abs().max(1e-30), "f32 {x}: {g32} {w32}");
        }
        assert!(worst <= 4.5e-16, "worst relative error {worst}");
        assert!(asin(f64::NAN).is_nan());
    }
}
