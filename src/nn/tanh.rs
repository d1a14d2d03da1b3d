//! Fast single-precision tanh.
//!
//! `f32::tanh` is a libm call (~12 ns); this branch-free rational
//! approximation (the 13/6-degree odd/even interpolant Eigen uses for float)
//! costs about 1 ns and vectorizes over slices. Its error against the exact
//! tanh is below 5e-7 absolute and relative (about 3 ulp; see the test), and
//! |tanh(x)| ≤ 1 always holds, so the backward factor 1 − y² is never
//! negative.

/// Beyond ±9 tanh is ±1 in single precision.
const CLAMP: f32 = 9.0;

// Numerator coefficients (odd powers x¹..x¹³).
const A1: f32 = 4.893_524_6e-3;
const A3: f32 = 6.372_619_5e-4;
const A5: f32 = 1.485_722_4e-5;
const A7: f32 = 5.122_297e-8;
const A9: f32 = -8.604_672e-11;
const A11: f32 = 2.000_188e-13;
const A13: f32 = -2.760_768_6e-16;
// Denominator coefficients (even powers x⁰..x⁶).
const B0: f32 = 4.893_525e-3;
const B2: f32 = 2.268_434_5e-3;
const B4: f32 = 1.185_347_1e-4;
const B6: f32 = 1.198_258_4e-6;

/// tanh(x) by rational approximation; NaN maps to NaN.
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let p = ((((((A13 * x2 + A11) * x2 + A9) * x2 + A7) * x2 + A5) * x2 + A3) * x2 + A1) * x;
    let q = ((B6 * x2 + B4) * x2 + B2) * x2 + B0;
    (p / q).clamp(-1.0, 1.0)
}

/// Applies [`tanh`] to every element of `xs` in place.
#[inline]
pub fn tanh_in_place(xs: &mut [f32]) {
    for x in xs {
        *x = tanh(*x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_exact_tanh_on_dense_grid() {
        let (mut worst_abs, mut worst_rel) = (0.0f64, 0.0f64);
        let n = 2_000_000;
        for i in 0..=n {
            let x = -12.0 + 24.0 * i as f64 / n as f64;
            let xf = x as f32;
            let exact = (xf as f64).tanh();
            let approx = tanh(xf) as f64;
            assert!(approx.abs() <= 1.0);
            let abs = (approx - exact).abs();
            worst_abs = worst_abs.max(abs);
            if exact.abs() > 1e-30 {
                worst_rel = worst_rel.max(abs / exact.abs());
            }
        }
        println!("fast tanh: worst abs error {worst_abs:.3e}, worst rel error {worst_rel:.3e}");
        // Measured: 4.0e-7 both (about 3.4 ulp, near |x| = 5.9).
        assert!(worst_abs < 5e-7, "worst abs error {worst_abs}");
        assert!(worst_rel < 5e-7, "worst rel error {worst_rel}");
    }

    #[test]
    fn odd_exact_at_zero_saturates_and_propagates_nan() {
        assert_eq!(tanh(0.0), 0.0);
        for x in [0.1f32, 0.7, 2.5, 8.0, 30.0] {
            assert_eq!(tanh(-x), -tanh(x));
        }
        assert_eq!(tanh(1e6), 1.0);
        assert_eq!(tanh(f32::INFINITY), 1.0);
        assert_eq!(tanh(f32::NEG_INFINITY), -1.0);
        assert!(tanh(f32::NAN).is_nan());
        let mut v = [0.5f32, -3.0];
        tanh_in_place(&mut v);
        assert_eq!(v, [tanh(0.5), tanh(-3.0)]);
    }
}
