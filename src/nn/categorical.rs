//! Categorical distribution over K classes given by logits: the gating
//! controller's output. Numerically stable for any finite logits; all
//! functions work on one sample's slices and allocate nothing.

use rand::{Rng, RngExt};

/// ln Σ exp(x_k), stable (shifted by the maximum). −∞ for an empty slice.
pub fn logsumexp(x: &[f32]) -> f32 {
    let max = x.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    if max == f32::NEG_INFINITY {
        return max;
    }
    max + x.iter().map(|&v| (v - max).exp()).sum::<f32>().ln()
}

/// `out_k = logits_k − logsumexp(logits)`.
pub fn log_softmax(logits: &[f32], out: &mut [f32]) {
    assert_eq!(out.len(), logits.len(), "log_softmax: output length");
    let lse = logsumexp(logits);
    for (o, &l) in out.iter_mut().zip(logits) {
        *o = l - lse;
    }
}

/// `out_k = exp(logits_k) / Σ_j exp(logits_j)`.
pub fn softmax(logits: &[f32], out: &mut [f32]) {
    assert_eq!(out.len(), logits.len(), "softmax: output length");
    let lse = logsumexp(logits);
    for (o, &l) in out.iter_mut().zip(logits) {
        *o = (l - lse).exp();
    }
}

/// ln p(k) = logits_k − logsumexp(logits).
pub fn log_prob(logits: &[f32], k: usize) -> f32 {
    logits[k] - logsumexp(logits)
}

/// Draws a class index with probability proportional to `probs` (which
/// need not be normalized; all ≥ 0 with a positive sum).
pub fn sample<R: Rng + ?Sized>(probs: &[f32], rng: &mut R) -> usize {
    let total: f32 = probs.iter().sum();
    assert!(
        total > 0.0,
        "categorical::sample: probabilities sum to {total}"
    );
    let u = rng.random::<f32>() * total;
    let mut cum = 0.0;
    for (k, &p) in probs.iter().enumerate() {
        cum += p;
        if u < cum {
            return k;
        }
    }
    // Rounding left u at or above the final sum: take the last possible class.
    probs
        .iter()
        .rposition(|&p| p > 0.0)
        .expect("positive total")
}

/// Cross-entropy with soft targets, Σ_k −t_k·log_softmax(logits)_k, in nats.
pub fn cross_entropy(logits: &[f32], target: &[f32]) -> f32 {
    assert_eq!(target.len(), logits.len(), "cross_entropy: target length");
    let lse = logsumexp(logits);
    logits
        .iter()
        .zip(target)
        .map(|(&l, &t)| t * (lse - l))
        .sum()
}

/// **Adds** `scale` × ∂[`cross_entropy`]/∂logits = scale·(softmax·Σt − t)
/// into `d_logits`.
pub fn cross_entropy_grad(logits: &[f32], target: &[f32], scale: f32, d_logits: &mut [f32]) {
    assert_eq!(
        target.len(),
        logits.len(),
        "cross_entropy_grad: target length"
    );
    assert_eq!(
        d_logits.len(),
        logits.len(),
        "cross_entropy_grad: output length"
    );
    let lse = logsumexp(logits);
    let t_sum: f32 = target.iter().sum();
    for ((d, &l), &t) in d_logits.iter_mut().zip(logits).zip(target) {
        *d += scale * ((l - lse).exp() * t_sum - t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        let ln2 = 2f32.ln();
        assert!((logsumexp(&[0.0, 0.0]) - ln2).abs() < 1e-7);
        assert_eq!(logsumexp(&[]), f32::NEG_INFINITY);
        assert!((log_prob(&[0.0, ln2], 1) - (2f32 / 3.0).ln()).abs() < 1e-6);
        // CE of uniform logits against a one-hot target is ln K.
        assert!(
            (cross_entropy(&[1.0, 1.0, 1.0, 1.0], &[0.0, 1.0, 0.0, 0.0]) - 4f32.ln()).abs() < 1e-6
        );
        let mut d = [0.0f32; 2];
        cross_entropy_grad(&[0.0, 0.0], &[1.0, 0.0], 2.0, &mut d);
        assert_eq!(d, [-1.0, 1.0]);
    }
}
