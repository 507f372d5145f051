//! Sign bookkeeping of the event indicators.
//!
//! Convention: each indicator has a reference sign, that of its last nonzero value (0 while it
//! has never been nonzero). A value of exactly zero never changes the reference, so an indicator
//! that touches zero and returns to its side is no crossing. A crossing is a nonzero value of
//! the sign opposite to the reference. An indicator whose reference is still unknown adopts the
//! sign of its first nonzero value without an event.

/// Takes the sign of every nonzero value as the new reference.
#[inline]
pub fn adopt(signs: &mut [i8], z: &[f64]) {
    for (s, &v) in signs.iter_mut().zip(z) {
        // The sign of `v` without branches: +1, -1, or 0 for zero (and NaN).
        let sv = i8::from(v > 0.0) - i8::from(v < 0.0);
        *s = if sv != 0 { sv } else { *s };
    }
}

/// `min_i s_i·z_i` over the indicators with a known reference (`+∞` if none): negative exactly
/// when some indicator has crossed. Its first root is the earliest crossing.
#[inline]
pub fn margin(signs: &[i8], z: &[f64]) -> f64 {
    let mut least = f64::INFINITY;
    for (&s, &v) in signs.iter().zip(z) {
        // `s·v` for a reference of +1 or -1 is `v` or `-v` exactly.
        let term = if s > 0 { v } else { -v };
        // `f64::min` as one comparison: a NaN term is skipped as `min` skips it (of two
        // zeros either may stand, as with `min`; the sign of a zero margin decides nothing).
        least = if s != 0 && term < least { term } else { least };
    }
    least
}

/// Whether some indicator has crossed: `margin(signs, z) < 0` (the minimum is negative
/// exactly when some term is; NaN terms count in neither), in one pass.
#[inline]
pub fn any_crossed(signs: &[i8], z: &[f64]) -> bool {
    // An unknown reference (0) gives a zero or a NaN product, never a negative one.
    signs
        .iter()
        .zip(z)
        .fold(false, |any, (&s, &v)| any | (f64::from(s) * v < 0.0))
}

/// Marks every crossed indicator.
pub fn crossed(signs: &[i8], z: &[f64], out: &mut [bool]) {
    for ((o, &s), &v) in out.iter_mut().zip(signs).zip(z) {
        *o = f64::from(s) * v < 0.0;
    }
}

/// Whether every value is finite, in one pass without branches: a finite value times zero is
/// zero, an infinity or a NaN times zero is a NaN, and a NaN stays one through the sum.
#[inline]
pub fn all_finite(v: &[f64]) -> bool {
    // Two sums, independent, so that pairs go through one vector operation; the order of the
    // additions does not matter, every term being a zero or a NaN.
    let mut pairs = v.chunks_exact(2);
    let mut acc = [0.0f64; 2];
    for p in &mut pairs {
        acc[0] += p[0] * 0.0;
        acc[1] += p[1] * 0.0;
    }
    let rest = pairs.remainder().iter().fold(0.0, |acc, &x| acc + x * 0.0);
    acc[0] + acc[1] + rest == 0.0
}

/// Index of the first non-finite value, if any.
pub fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossings_and_adopted_signs_follow_the_convention() {
        let values = [
            f64::NEG_INFINITY,
            -2.0,
            -1e-300,
            -0.0,
            0.0,
            1e-300,
            3.0,
            f64::INFINITY,
            f64::NAN,
        ];
        for &s0 in &[-1i8, 0, 1] {
            for &s1 in &[-1i8, 0, 1] {
                for &v0 in &values {
                    for &v1 in &values {
                        let (signs, z) = ([s0, s1], [v0, v1]);
                        let crossed_one =
                            |s: i8, v: f64| (s == 1 && v < 0.0) || (s == -1 && v > 0.0);
                        let expected = crossed_one(s0, v0) || crossed_one(s1, v1);
                        assert_eq!(any_crossed(&signs, &z), expected, "{signs:?} {z:?}");
                        assert_eq!(margin(&signs, &z) < 0.0, expected, "{signs:?} {z:?}");
                        let mut adopted = signs;
                        adopt(&mut adopted, &z);
                        for i in 0..2 {
                            let want = if z[i] > 0.0 {
                                1
                            } else if z[i] < 0.0 {
                                -1
                            } else {
                                signs[i]
                            };
                            assert_eq!(adopted[i], want, "{signs:?} {z:?}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn all_finite_sees_every_non_finite_value() {
        assert!(all_finite(&[]));
        assert!(all_finite(&[
            0.0,
            -0.0,
            f64::MAX,
            -f64::MAX,
            f64::MIN_POSITIVE,
            5e-324
        ]));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for i in 0..4 {
                let mut v = [1.0, -2.0, f64::MAX, 3.0];
                v[i] = bad;
                assert!(!all_finite(&v), "{v:?}");
            }
        }
        // Infinities of both signs together (their zero products are NaNs, not a cancelling sum).
        assert!(!all_finite(&[f64::INFINITY, f64::NEG_INFINITY]));
    }

    #[test]
    fn zero_keeps_the_last_nonzero_sign() {
        let mut s = [0i8; 3];
        adopt(&mut s, &[1.0, 0.0, -2.0]);
        assert_eq!(s, [1, 0, -1]);
        // A touch: zero, then back to the same side, is no crossing.
        adopt(&mut s, &[0.0, 0.0, 0.0]);
        assert_eq!(s, [1, 0, -1]);
        assert!(!any_crossed(&s, &[0.0, 5.0, -1.0]));
        // Unknown reference adopts silently; a real crossing is seen.
        assert!(!any_crossed(&s, &[1.0, -3.0, -1.0]));
        assert!(any_crossed(&s, &[-1e-300, 0.0, 0.0]));
        let mut c = [false; 3];
        crossed(&s, &[-1.0, 7.0, 2.0], &mut c);
        assert_eq!(c, [true, false, true]);
        assert_eq!(margin(&s, &[-1.0, 7.0, 2.0]), -2.0);
        assert_eq!(margin(&[0, 0], &[1.0, -1.0]), f64::INFINITY);
    }
}
