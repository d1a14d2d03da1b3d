//! Diagonal Gaussian with a state-independent log standard deviation: the
//! action distribution of each subpolicy. All functions work on slices of
//! one action's dimensions and allocate nothing.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

/// ½·ln(2π).
const HALF_LN_2PI: f32 = 0.918_938_5;

/// ln N(a; mean, diag(exp(log_std))²), summed over the dimensions (including
/// the −½ ln 2π terms).
pub fn log_prob(a: &[f32], mean: &[f32], log_std: &[f32]) -> f32 {
    check(a, mean, log_std);
    a.iter()
        .zip(mean)
        .zip(log_std)
        .map(|((&a, &mu), &ls)| {
            let z = (a - mu) * (-ls).exp();
            -0.5 * z * z - ls - HALF_LN_2PI
        })
        .sum()
}

/// **Adds** `scale` × ∂ ln p/∂mean = scale·(a − μ)/σ² into `d_mean` and
/// `scale` × ∂ ln p/∂log_std = scale·(z² − 1), z = (a − μ)/σ, into
/// `d_log_std`. `scale` is the loss's weight on this log-probability (e.g.
/// −advantage/batch); accumulating lets one `d_log_std` collect a whole
/// batch.
pub fn log_prob_grad(
    a: &[f32],
    mean: &[f32],
    log_std: &[f32],
    scale: f32,
    d_mean: &mut [f32],
    d_log_std: &mut [f32],
) {
    check(a, mean, log_std);
    assert_eq!(d_mean.len(), a.len(), "gaussian: d_mean length");
    assert_eq!(d_log_std.len(), a.len(), "gaussian: d_log_std length");
    for i in 0..a.len() {
        let inv_std = (-log_std[i]).exp();
        let z = (a[i] - mean[i]) * inv_std;
        d_mean[i] += scale * z * inv_std;
        d_log_std[i] += scale * (z * z - 1.0);
    }
}

/// Draws `out = mean + exp(log_std) ⊙ ε`, ε ~ N(0, I).
pub fn sample<R: Rng + ?Sized>(mean: &[f32], log_std: &[f32], rng: &mut R, out: &mut [f32]) {
    assert_eq!(log_std.len(), mean.len(), "gaussian: log_std length");
    assert_eq!(out.len(), mean.len(), "gaussian: output length");
    for ((o, &mu), &ls) in out.iter_mut().zip(mean).zip(log_std) {
        let eps: f32 = StandardNormal.sample(rng);
        *o = mu + ls.exp() * eps;
    }
}

/// Differential entropy Σ (log_std + ½ ln(2πe)), in nats. Its gradient with
/// respect to each log_std is 1.
pub fn entropy(log_std: &[f32]) -> f32 {
    log_std.iter().map(|&ls| ls + HALF_LN_2PI + 0.5).sum()
}

fn check(a: &[f32], mean: &[f32], log_std: &[f32]) {
    assert_eq!(mean.len(), a.len(), "gaussian: mean length");
    assert_eq!(log_std.len(), a.len(), "gaussian: log_std length");
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn log_prob_by_hand() {
        // 1-D standard normal at 0: −½ ln 2π.
        assert!((log_prob(&[0.0], &[0.0], &[0.0]) + 0.918_938_5).abs() < 1e-6);
        // N(1, 2²) at a = 3: z = 1, ln p = −½ − ln 2 − ½ ln 2π.
        let lp = log_prob(&[3.0], &[1.0], &[2f32.ln()]) as f64;
        let expected = -0.5 - 2f64.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln();
        assert!((lp - expected).abs() < 1e-6);
        // Two dimensions add.
        let two = log_prob(&[0.0, 3.0], &[0.0, 1.0], &[0.0, 2f32.ln()]);
        let one = log_prob(&[0.0], &[0.0], &[0.0]) + log_prob(&[3.0], &[1.0], &[2f32.ln()]);
        assert!((two - one).abs() < 1e-6);
    }

    #[test]
    fn entropy_by_hand() {
        let h = entropy(&[0.0, 1.0]) as f64;
        let expected = (2.0 * std::f64::consts::PI * std::f64::consts::E).ln() + 1.0;
        assert!((h - expected).abs() < 1e-6);
    }

    #[test]
    fn samples_have_requested_moments() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mean, log_std) = ([1.5f32, -2.0], [0.0f32, 0.5f32.ln()]);
        let n = 200_000;
        let (mut s, mut s2) = ([0.0f64; 2], [0.0f64; 2]);
        let mut out = [0.0f32; 2];
        for _ in 0..n {
            sample(&mean, &log_std, &mut rng, &mut out);
            for d in 0..2 {
                s[d] += out[d] as f64;
                s2[d] += (out[d] as f64).powi(2);
            }
        }
        for d in 0..2 {
            let m = s[d] / n as f64;
            let sd = (s2[d] / n as f64 - m * m).sqrt();
            let want_sd = (log_std[d] as f64).exp();
            // Standard errors: σ/√n ≈ 2.2e-3 for the mean, ≈ 1.6e-3 for σ.
            assert!((m - mean[d] as f64).abs() < 1e-2, "mean {m}");
            assert!((sd - want_sd).abs() < 1e-2, "std {sd}");
        }
    }
}
