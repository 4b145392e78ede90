//! Numerical building blocks shared by models and controllers.

pub mod cholesky;
pub mod jet;
pub mod lu;

pub use cholesky::Cholesky;
pub use jet::{Jet, Real};
pub use lu::Lu;

/// `x.floor()`, the same value for every `f64` (signed zeros, infinities and NaN included),
/// without a library call.
///
/// Why: on x86-64 without SSE4.1 (the default target) `f64::floor` is a call, and in the
/// extension it binds to `compiler_builtins`' software `floor` (17 instructions a call; the
/// gait reference takes one per sample, docs/assumptions.md AB). Every `f64` of magnitude
/// `2^52` or more is an integer (or not finite) and is its own floor; below that, truncation
/// toward zero through `i64` is exact, one is subtracted where it rounded up (negative
/// non-integers), and the sign is copied from `x` so that `floor(-0.0)` is `-0.0` (the only
/// zero result with a negative argument).
#[inline(always)]
pub fn floor(x: f64) -> f64 {
    const INTEGRAL: f64 = 4_503_599_627_370_496.0; // 2^52
    let a = x.abs();
    // Negated on purpose: NaN fails `a < 2^52` and takes this branch (one comparison).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(a < INTEGRAL) {
        return x;
    }
    // `a` rounded to an integer: below 2^52 the sum's unit in the last place is 1.
    let nearest = (a + INTEGRAL) - INTEGRAL;
    if x.is_sign_positive() {
        if nearest > a {
            nearest - 1.0
        } else {
            nearest
        }
    } else {
        -(if nearest < a { nearest + 1.0 } else { nearest })
    }
}

#[cfg(test)]
mod tests {
    use super::floor;

    fn same_bits(x: f64) {
        let (got, want) = (floor(x), x.floor());
        assert!(
            got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
            "floor({x:e}) = {got:e}, f64::floor gives {want:e}"
        );
    }

    #[test]
    fn floor_is_f64_floor_bit_for_bit() {
        let two52 = 4_503_599_627_370_496.0_f64;
        let special = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            0.5,
            -0.5,
            0.999_999_999_999_999_9,
            -0.999_999_999_999_999_9,
            1.0,
            -1.0,
            two52,
            -two52,
            two52 - 0.5,
            -(two52 - 0.5),
            two52 + 1.0,
            9.223_372_036_854_775e18,
            -9.223_372_036_854_775e18,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for x in special {
            same_bits(x);
            same_bits(f64::from_bits(x.to_bits().wrapping_add(1)));
            same_bits(f64::from_bits(x.to_bits().wrapping_sub(1)));
        }
        // Integers and their neighbours at every magnitude, and a deterministic spread of bit
        // patterns (every exponent, both signs).
        for k in -60..=60 {
            let x = 2f64.powi(k);
            for v in [x, -x, x + 1.0, -x - 1.0, x * 3.0, -x * 3.0] {
                same_bits(v);
                same_bits(f64::from_bits(v.to_bits() + 1));
                same_bits(f64::from_bits(v.to_bits() - 1));
            }
        }
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            same_bits(f64::from_bits(state));
        }
    }
}
