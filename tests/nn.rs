//! Behaviour of the `nn` module: every gradient against central finite
//! differences, batched vs single-sample forward, initializations, Adam,
//! learning sanity, the normalizer, the categorical distribution,
//! allocation-freedom of the acting paths, and checkpoint validation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use mphrl::nn::{
    categorical, gaussian, grad_norm, Adam, AdamConfig, Init, Mlp, MlpCache, MlpWorkspace, NnError,
    NormalizerConfig, RunningNormalizer,
};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

// ---------------------------------------------------------------------------
// Allocation counting (per thread, so parallel tests do not interfere).

struct CountingAlloc;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count_one();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

/// Heap allocations made by this thread while running `f`.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(|c| c.get());
    f();
    ALLOCATIONS.with(|c| c.get()) - before
}

// ---------------------------------------------------------------------------
// Helpers.

fn uniform_matrix(
    rows: usize,
    cols: usize,
    lo: f32,
    hi: f32,
    rng: &mut ChaCha8Rng,
) -> DMatrix<f32> {
    DMatrix::from_fn(rows, cols, |_, _| rng.random_range(lo..hi))
}

fn uniform_vec(n: usize, lo: f32, hi: f32, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(lo..hi)).collect()
}

/// Running comparison of analytic and numeric gradients.
#[derive(Default)]
struct GradCheck {
    checked: usize,
    worst_abs: f64,
    /// Among entries with |gradient| ≥ 1e-2, where relative error means
    /// something.
    worst_rel: f64,
}

impl GradCheck {
    /// Asserts |analytic − numeric| < 1e-4 or relative error < 1e-2.
    fn compare(&mut self, what: &str, i: usize, analytic: f64, numeric: f64) {
        let abs = (analytic - numeric).abs();
        let scale = analytic.abs().max(numeric.abs());
        let rel = abs / scale;
        self.checked += 1;
        self.worst_abs = self.worst_abs.max(abs);
        if scale >= 1e-2 {
            self.worst_rel = self.worst_rel.max(rel);
        }
        assert!(
            abs < 1e-4 || rel < 1e-2,
            "{what}[{i}]: analytic {analytic}, numeric {numeric}, rel {rel}"
        );
    }

    fn report(&self, what: &str) {
        println!(
            "{what} gradient check: {} entries, worst abs error {:.2e}, worst rel error {:.2e} (|g| >= 1e-2)",
            self.checked, self.worst_abs, self.worst_rel
        );
    }
}

/// Fourth-order central finite difference of `loss` with respect to `x[i]`:
/// [8(f(x+h) − f(x−h)) − (f(x+2h) − f(x−2h))] / 12h. Its truncation error is
/// O(h⁴), so h can be large enough (2e-2) that f32 rounding in the forward
/// pass (about 1e-6 / h in the gradient) stays far below the tolerance.
fn central_diff(x: &mut [f32], i: usize, h: f32, mut loss: impl FnMut(&[f32]) -> f64) -> f64 {
    let orig = x[i];
    let mut at = |step: f32| {
        x[i] = orig + step;
        loss(x)
    };
    let (p1, m1, p2, m2) = (at(h), at(-h), at(2.0 * h), at(-2.0 * h));
    x[i] = orig;
    (8.0 * (p1 - m1) - (p2 - m2)) / (12.0 * h as f64)
}

/// Compares `analytic[i]` with the finite difference of `loss` in `x[i]`
/// for every i.
fn check_gradient(
    report: &mut GradCheck,
    what: &str,
    analytic: &[f32],
    x: &mut [f32],
    mut loss: impl FnMut(&[f32]) -> f64,
) {
    assert_eq!(analytic.len(), x.len(), "{what}: gradient length");
    for (i, &a) in analytic.iter().enumerate() {
        let numeric = central_diff(x, i, H, &mut loss);
        report.compare(what, i, a as f64, numeric);
    }
}

/// L = Σ w ⊙ mlp(x), accumulated in f64.
fn weighted_output(mlp: &Mlp, x: &DMatrix<f32>, w: &DMatrix<f32>, cache: &mut MlpCache) -> f64 {
    mlp.forward(x, cache);
    cache
        .output()
        .iter()
        .zip(w.iter())
        .map(|(&o, &w)| o as f64 * w as f64)
        .sum()
}

const H: f32 = 2e-2;

// ---------------------------------------------------------------------------
// MLP gradients.

fn check_mlp_gradients(sizes: &[usize], init: Init, n: usize, seed: u64, report: &mut GradCheck) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut mlp = Mlp::new(sizes, init, &mut rng).unwrap();
    // Nonzero biases, so that their effect on the tanh slopes is exercised.
    for l in 0..mlp.num_layers() {
        let b = mlp.layer(l).bias;
        for p in &mut mlp.params_mut()[b] {
            *p = rng.random_range(-0.5..0.5);
        }
    }
    let mut x = uniform_matrix(mlp.input_dim(), n, -2.0, 2.0, &mut rng);
    let w = uniform_matrix(mlp.output_dim(), n, -1.0, 1.0, &mut rng);
    let mut cache = MlpCache::default();

    mlp.forward(&x, &mut cache);
    let mut grad = vec![0.0f32; mlp.num_params()];
    let mut dx = DMatrix::zeros(0, 0);
    mlp.backward(&mut cache, &w, &mut grad, Some(&mut dx));
    assert_eq!(dx.shape(), (mlp.input_dim(), n));

    let mut params = mlp.params().to_vec();
    check_gradient(
        report,
        &format!("{sizes:?} {init:?} n={n} dθ"),
        &grad,
        &mut params,
        |p| {
            mlp.params_mut().copy_from_slice(p);
            weighted_output(&mlp, &x, &w, &mut cache)
        },
    );
    mlp.params_mut().copy_from_slice(&params);

    let mut xs = x.as_slice().to_vec();
    check_gradient(
        report,
        &format!("{sizes:?} {init:?} n={n} dx"),
        dx.as_slice(),
        &mut xs,
        |v| {
            x.as_mut_slice().copy_from_slice(v);
            weighted_output(&mlp, &x, &w, &mut cache)
        },
    );
}

#[test]
fn mlp_gradients_match_finite_differences() {
    let mut report = GradCheck::default();
    let shapes: [(&[usize], usize); 6] = [
        (&[3, 5, 4, 2], 7),
        (&[1, 16, 16, 1], 1),
        (&[6, 8, 1], 4),
        (&[4, 3], 3),
        (&[10, 7, 6, 5, 3], 2),
        (&[12, 64, 64, 8], 9),
    ];
    for (k, (sizes, n)) in shapes.iter().enumerate() {
        for init in [Init::NormC(1.0), Init::Glorot] {
            check_mlp_gradients(sizes, init, *n, 100 + k as u64, &mut report);
        }
    }
    report.report("MLP");
}

#[test]
fn backward_accumulates_and_follows_batch_size_changes() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mlp = Mlp::new(&[4, 6, 3], Init::NormC(1.0), &mut rng).unwrap();
    let mut cache = MlpCache::default();
    let mut once = vec![0.0f32; mlp.num_params()];
    let mut twice = vec![0.0f32; mlp.num_params()];
    for n in [5, 3, 5] {
        let x = uniform_matrix(4, n, -1.0, 1.0, &mut rng);
        let w = uniform_matrix(3, n, -1.0, 1.0, &mut rng);
        mlp.forward(&x, &mut cache);
        assert_eq!(cache.batch_size(), n);
        assert_eq!(cache.output().shape(), (3, n));
        once.fill(0.0);
        twice.fill(0.0);
        mlp.backward(&mut cache, &w, &mut once, None);
        mlp.backward(&mut cache, &w, &mut twice, None);
        mlp.backward(&mut cache, &w, &mut twice, None);
        for (a, b) in once.iter().zip(&twice) {
            assert!((2.0 * a - b).abs() <= 1e-6 * a.abs().max(1.0));
        }
        // The batched output still matches a fresh single-sample pass.
        let mut ws = MlpWorkspace::new(&mlp);
        let mut out = [0.0f32; 3];
        for s in 0..n {
            mlp.forward_one(x.column(s).as_slice(), &mut ws, &mut out);
            for (k, o) in out.iter().enumerate() {
                assert!((o - cache.output()[(k, s)]).abs() < 1e-6);
            }
        }
    }
}

// ---------------------------------------------------------------------------
// Distributions' gradients.

#[test]
fn gaussian_log_prob_gradients_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut report = GradCheck::default();
    for dim in [1, 3, 8] {
        let a = uniform_vec(dim, -2.0, 2.0, &mut rng);
        let mut mean = uniform_vec(dim, -1.0, 1.0, &mut rng);
        let mut log_std = uniform_vec(dim, -1.0, 0.5, &mut rng);
        let scale = 0.7;
        // Start from nonzero values: the gradients must be added.
        let mut d_mean = vec![0.25f32; dim];
        let mut d_log_std = vec![-0.5f32; dim];
        gaussian::log_prob_grad(&a, &mean, &log_std, scale, &mut d_mean, &mut d_log_std);
        let added = |d: &[f32], start: f32| d.iter().map(|v| v - start).collect::<Vec<_>>();
        let ls = log_std.clone();
        check_gradient(
            &mut report,
            "gaussian d_mean",
            &added(&d_mean, 0.25),
            &mut mean,
            |m| scale as f64 * gaussian::log_prob(&a, m, &ls) as f64,
        );
        let mu = mean.clone();
        check_gradient(
            &mut report,
            "gaussian d_log_std",
            &added(&d_log_std, -0.5),
            &mut log_std,
            |l| scale as f64 * gaussian::log_prob(&a, &mu, l) as f64,
        );
    }
    report.report("Gaussian");
}

#[test]
fn categorical_cross_entropy_gradients_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let mut report = GradCheck::default();
    for k in [1, 2, 4, 12] {
        let mut logits = uniform_vec(k, -3.0, 3.0, &mut rng);
        // Soft targets that do not sum to 1, to exercise the Σt factor.
        let target = uniform_vec(k, 0.0, 0.6, &mut rng);
        let scale = -1.3;
        let mut d = vec![0.1f32; k];
        categorical::cross_entropy_grad(&logits, &target, scale, &mut d);
        let added: Vec<f32> = d.iter().map(|v| v - 0.1).collect();
        check_gradient(
            &mut report,
            "cross-entropy d_logits",
            &added,
            &mut logits,
            |l| scale as f64 * categorical::cross_entropy(l, &target) as f64,
        );
    }
    report.report("Cross-entropy");
}

/// L = Σ_s c_s · ln N(a_s; mlp(x_s), exp(log_std)): the chain from the
/// Gaussian's mean gradient through the MLP, and the shared log-std.
#[test]
fn composite_mlp_gaussian_gradients_match_finite_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let (in_dim, act_dim, n) = (5, 3, 6);
    let mut mlp = Mlp::new(&[in_dim, 8, 8, act_dim], Init::NormC(1.0), &mut rng).unwrap();
    let x = uniform_matrix(in_dim, n, -2.0, 2.0, &mut rng);
    let actions = uniform_matrix(act_dim, n, -2.0, 2.0, &mut rng);
    let coef = uniform_vec(n, -1.0, 1.0, &mut rng);
    let log_std = uniform_vec(act_dim, -0.8, 0.3, &mut rng);
    let mut cache = MlpCache::default();

    let loss = |mlp: &Mlp, log_std: &[f32], cache: &mut MlpCache| -> f64 {
        mlp.forward(&x, cache);
        (0..n)
            .map(|s| {
                let mean = cache.output().column(s);
                let a = actions.column(s);
                coef[s] as f64 * gaussian::log_prob(a.as_slice(), mean.as_slice(), log_std) as f64
            })
            .sum()
    };

    mlp.forward(&x, &mut cache);
    let mut d_out = DMatrix::zeros(act_dim, n);
    let mut d_log_std = vec![0.0f32; act_dim];
    for (s, &c) in coef.iter().enumerate() {
        let mean = cache.output().column(s).clone_owned();
        gaussian::log_prob_grad(
            actions.column(s).as_slice(),
            mean.as_slice(),
            &log_std,
            c,
            d_out.column_mut(s).as_mut_slice(),
            &mut d_log_std,
        );
    }
    let mut grad = vec![0.0f32; mlp.num_params()];
    mlp.backward(&mut cache, &d_out, &mut grad, None);

    let mut report = GradCheck::default();
    let mut params = mlp.params().to_vec();
    check_gradient(&mut report, "composite dθ", &grad, &mut params, |p| {
        mlp.params_mut().copy_from_slice(p);
        loss(&mlp, &log_std, &mut cache)
    });
    mlp.params_mut().copy_from_slice(&params);
    let mut ls = log_std.clone();
    check_gradient(
        &mut report,
        "composite d_log_std",
        &d_log_std,
        &mut ls,
        |l| loss(&mlp, l, &mut cache),
    );
    report.report("Composite");
}

// ---------------------------------------------------------------------------
// Forward passes.

#[test]
fn forward_one_equals_batched_forward() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for (sizes, init) in [
        (&[121usize, 64, 64, 8][..], Init::NormC(1.0)),
        (&[121, 16, 16, 8][..], Init::NormC(1.0)),
        (&[121, 64, 64, 8][..], Init::Glorot),
        (&[7, 2][..], Init::Glorot),
        // Widths with a full 16-row block plus a remainder.
        (&[5, 20, 33, 3][..], Init::NormC(1.0)),
    ] {
        let mlp = Mlp::new(sizes, init, &mut rng).unwrap();
        let x = uniform_matrix(mlp.input_dim(), 50, -3.0, 3.0, &mut rng);
        let mut cache = MlpCache::default();
        mlp.forward(&x, &mut cache);
        let mut ws = MlpWorkspace::new(&mlp);
        let mut out = vec![0.0f32; mlp.output_dim()];
        let mut worst = 0.0f32;
        for s in 0..x.ncols() {
            mlp.forward_one(x.column(s).as_slice(), &mut ws, &mut out);
            for (k, &o) in out.iter().enumerate() {
                worst = worst.max((o - cache.output()[(k, s)]).abs());
            }
        }
        assert!(
            worst < 1e-6,
            "{sizes:?}: forward_one differs from forward by {worst}"
        );
    }
}

#[test]
fn forward_one_allocates_nothing() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mlp = Mlp::new(&[121, 64, 64, 8], Init::NormC(1.0), &mut rng).unwrap();
    let x = uniform_vec(121, -1.0, 1.0, &mut rng);
    let mut ws = MlpWorkspace::new(&mlp);
    let mut out = [0.0f32; 8];
    let mut sum = 0.0f32;
    let n = allocations_during(|| {
        for _ in 0..1000 {
            mlp.forward_one(&x, &mut ws, &mut out);
            sum += out[0];
        }
    });
    assert_eq!(n, 0);
    assert!(sum.is_finite());
}

#[test]
fn acting_helpers_allocate_nothing() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let dim = 8;
    let mean = uniform_vec(dim, -1.0, 1.0, &mut rng);
    let log_std = vec![-0.5f32; dim];
    let mut a = vec![0.0f32; dim];
    let mut d_mean = vec![0.0f32; dim];
    let mut d_log_std = vec![0.0f32; dim];
    let logits = uniform_vec(4, -2.0, 2.0, &mut rng);
    let mut probs = [0.0f32; 4];
    let mut norm = RunningNormalizer::new(dim, NormalizerConfig::default()).unwrap();
    norm.update(&uniform_vec(dim * 10, -3.0, 3.0, &mut rng));
    let mut normalized = vec![0.0f32; dim];
    let mut adam = Adam::new(dim, AdamConfig::default()).unwrap();
    let mut params = vec![0.5f32; dim];
    let mut checksum = 0.0f32;
    let n = allocations_during(|| {
        for _ in 0..100 {
            gaussian::sample(&mean, &log_std, &mut rng, &mut a);
            checksum += gaussian::log_prob(&a, &mean, &log_std) + gaussian::entropy(&log_std);
            gaussian::log_prob_grad(&a, &mean, &log_std, 1.0, &mut d_mean, &mut d_log_std);
            categorical::softmax(&logits, &mut probs);
            checksum += categorical::sample(&probs, &mut rng) as f32;
            checksum += categorical::cross_entropy(&logits, &probs);
            norm.normalize(&a, &mut normalized);
            norm.update_one(&a);
            adam.step(&mut params, &d_mean, 1e-3);
        }
    });
    assert_eq!(n, 0);
    assert!(checksum.is_finite());
}

// ---------------------------------------------------------------------------
// Initialization.

#[test]
fn normc_rows_have_requested_norm_and_zero_biases() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for std in [1.0f32, 0.01] {
        let mlp = Mlp::new(&[20, 16, 16, 4], Init::NormC(std), &mut rng).unwrap();
        for l in 0..mlp.num_layers() {
            let w = mlp.weights(l);
            for i in 0..w.nrows() {
                let norm = w
                    .row(i)
                    .iter()
                    .map(|&v| (v as f64).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    (norm - std as f64).abs() < 1e-6 * std as f64 + 1e-7,
                    "row norm {norm}"
                );
            }
            assert!(mlp.bias(l).iter().all(|&b| b == 0.0));
        }
    }
}

#[test]
fn glorot_weights_within_bound_and_spread() {
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mlp = Mlp::new(&[30, 64, 8], Init::Glorot, &mut rng).unwrap();
    for l in 0..mlp.num_layers() {
        let lay = mlp.layer(l);
        let bound = (6.0 / (lay.n_in + lay.n_out) as f32).sqrt();
        let w = &mlp.params()[lay.weights];
        assert!(w.iter().all(|v| v.abs() < bound));
        // Uniform on (−r, r): variance r²/3.
        let var = w.iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / w.len() as f64;
        let want = (bound as f64).powi(2) / 3.0;
        assert!((var / want - 1.0).abs() < 0.15, "variance {var} vs {want}");
        assert!(mlp.bias(l).iter().all(|&b| b == 0.0));
    }
}

#[test]
fn initialization_is_a_function_of_the_seed() {
    let make = |seed| {
        Mlp::new(
            &[5, 16, 16, 2],
            Init::NormC(1.0),
            &mut ChaCha8Rng::seed_from_u64(seed),
        )
        .unwrap()
    };
    assert_eq!(make(7), make(7));
    assert_ne!(make(7).params(), make(8).params());
}

#[test]
fn output_layer_can_be_reinitialized() {
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let mut mlp = Mlp::new(&[6, 16, 16, 3], Init::NormC(1.0), &mut rng).unwrap();
    let hidden = mlp.params()[..mlp.layer(2).weights.start].to_vec();
    let last = mlp.num_layers() - 1;
    mlp.init_layer(last, Init::NormC(0.01), &mut rng).unwrap();
    assert_eq!(&mlp.params()[..hidden.len()], &hidden[..]);
    let w = mlp.weights(last);
    for i in 0..w.nrows() {
        assert!((w.row(i).norm() - 0.01).abs() < 1e-7);
    }
}

// ---------------------------------------------------------------------------
// Adam.

#[test]
fn adam_matches_hand_computed_steps() {
    let mut adam = Adam::new(2, AdamConfig::default()).unwrap();
    let mut p = [1.0f32, -2.0];
    // m1 = 0.1 g, v1 = 0.001 g², step size 0.1·√0.001/0.1; so each entry
    // moves by 0.1·|g|/(|g| + 1e-5/√0.001) against its gradient.
    adam.step(&mut p, &[0.5, -1.0], 0.1);
    assert_eq!(adam.t(), 1);
    assert!(
        (p[0] as f64 - 0.900_063_205_578_485_6).abs() < 1e-6,
        "{p:?}"
    );
    assert!((p[1] as f64 - -1.900_031_612_779_763).abs() < 1e-6, "{p:?}");
    // m2 = (0.07, 0.11), v2 = (3.1225e-4, 4.999e-3), step 0.1·√(1−0.999²)/(1−0.9²).
    adam.step(&mut p, &[0.25, 2.0], 0.1);
    assert!(
        (p[0] as f64 - 0.806_897_965_009_591_5).abs() < 1e-6,
        "{p:?}"
    );
    assert!(
        (p[1] as f64 - -1.936_636_788_212_039_2).abs() < 1e-6,
        "{p:?}"
    );
    adam.reset();
    assert_eq!(adam.t(), 0);
    let mut q = [1.0f32, -2.0];
    adam.step(&mut q, &[0.5, -1.0], 0.1);
    assert!((q[0] as f64 - 0.900_063_205_578_485_6).abs() < 1e-6);
}

#[test]
fn adam_minimizes_a_quadratic() {
    // f(p) = Σ c_i (p_i − t_i)², badly scaled on purpose.
    let c = [100.0f32, 1.0, 0.01];
    let t = [1.0f32, -3.0, 0.5];
    let mut p = [0.0f32; 3];
    let mut adam = Adam::new(3, AdamConfig::default()).unwrap();
    let mut g = [0.0f32; 3];
    for step in 0..4000 {
        for i in 0..3 {
            g[i] = 2.0 * c[i] * (p[i] - t[i]);
        }
        let lr = if step < 3000 { 1e-2 } else { 1e-3 };
        adam.step(&mut p, &g, lr);
    }
    for i in 0..3 {
        assert!((p[i] - t[i]).abs() < 1e-2, "p = {p:?}");
    }
}

#[test]
fn adam_clip_caps_the_gradient_norm() {
    let clipped = AdamConfig {
        max_grad_norm: Some(1.0),
        ..AdamConfig::default()
    };
    let mut with_clip = Adam::new(2, clipped).unwrap();
    let mut by_hand = Adam::new(2, AdamConfig::default()).unwrap();
    let mut unclipped = Adam::new(2, AdamConfig::default()).unwrap();
    let (mut p1, mut p2, mut p3) = ([0.0f32; 2], [0.0f32; 2], [0.0f32; 2]);
    // A gradient of norm 500 enters the moments as one of norm 1; one below
    // the cap enters unchanged.
    for g in [[300.0f32, -400.0], [0.3, 0.4], [-60.0, 80.0]] {
        let n = grad_norm(&g);
        let capped = if n > 1.0 { [g[0] / n, g[1] / n] } else { g };
        with_clip.step(&mut p1, &g, 0.1);
        by_hand.step(&mut p2, &capped, 0.1);
        unclipped.step(&mut p3, &g, 0.1);
    }
    for i in 0..2 {
        assert!((p1[i] - p2[i]).abs() < 1e-6, "{p1:?} vs {p2:?}");
    }
    assert!(
        (p1[0] - p3[0]).abs() > 1e-3,
        "clipping had no effect: {p1:?} vs {p3:?}"
    );
}

// ---------------------------------------------------------------------------
// Learning sanity.

#[test]
fn mlp_with_adam_fits_sine() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let mut mlp = Mlp::new(&[1, 16, 16, 1], Init::Glorot, &mut rng).unwrap();
    let n = 256;
    let pi = std::f32::consts::PI;
    let x = DMatrix::from_fn(1, n, |_, j| -pi + 2.0 * pi * j as f32 / (n - 1) as f32);
    let y = x.map(f32::sin);
    let mut adam = Adam::new(mlp.num_params(), AdamConfig::default()).unwrap();
    let mut cache = MlpCache::default();
    let mut grad = vec![0.0f32; mlp.num_params()];
    let mut d_out = DMatrix::zeros(1, n);
    let mut mse = f32::INFINITY;
    for step in 0..3000 {
        mlp.forward(&x, &mut cache);
        let err = cache.output() - &y;
        mse = err.iter().map(|e| e * e).sum::<f32>() / n as f32;
        d_out.copy_from(&(err * (2.0 / n as f32)));
        grad.fill(0.0);
        mlp.backward(&mut cache, &d_out, &mut grad, None);
        let lr = if step < 2000 { 1e-2 } else { 2e-3 };
        let params = mlp.params_mut();
        adam.step(params, &grad, lr);
    }
    println!("sine fit: MSE {mse:.2e} after 3000 steps");
    assert!(mse < 1e-2, "MSE {mse}");
}

// ---------------------------------------------------------------------------
// Normalizer.

#[test]
fn normalizer_matches_direct_statistics() {
    let mut rng = ChaCha8Rng::seed_from_u64(51);
    let dim = 4;
    let (centers, scales) = ([10.0f32, -3.0, 0.0, 250.0], [2.0f32, 0.5, 7.0, 40.0]);
    let n = 5000;
    let data: Vec<f32> = (0..n * dim)
        .map(|k| centers[k % dim] + scales[k % dim] * rng.random_range(-1.0f32..1.0))
        .collect();
    let mut norm = RunningNormalizer::new(dim, NormalizerConfig::default()).unwrap();
    // Chunks of uneven sizes, then single samples.
    let (chunked, singles) = data.split_at((n - 10) * dim);
    let mut start = 0;
    for (k, size) in [1usize, 7, 300, 2000].iter().cycle().enumerate() {
        if start >= chunked.len() {
            break;
        }
        let end = (start + size * dim).min(chunked.len());
        norm.update(&chunked[start..end]);
        start = end;
        assert!(k < 10_000);
    }
    for x in singles.chunks_exact(dim) {
        norm.update_one(x);
    }
    assert!((norm.count() - (n as f64 + 1e-2)).abs() < 1e-9);
    for d in 0..dim {
        // Direct f64 statistics including the prior (sum 0, sumsq 1e-2, count 1e-2).
        let xs = data.iter().skip(d).step_by(dim).map(|&v| v as f64);
        let (s, q) = xs.fold((0.0, 1e-2), |(s, q), v| (s + v, q + v * v));
        let count = n as f64 + 1e-2;
        let mean = s / count;
        let std = (q / count - mean * mean).max(1e-2).sqrt();
        assert!((norm.mean()[d] as f64 - mean).abs() < 1e-5 * mean.abs().max(1.0));
        assert!((norm.std()[d] as f64 - std).abs() < 1e-5 * std);
        // The value one std above the mean normalizes to 1.
        let mut x = norm.mean().to_vec();
        x[d] += norm.std()[d];
        let mut out = vec![0.0f32; dim];
        norm.normalize(&x, &mut out);
        assert!((out[d] - 1.0).abs() < 1e-4, "{out:?}");
    }
    // All at once gives the same state as in chunks.
    let mut at_once = RunningNormalizer::new(dim, NormalizerConfig::default()).unwrap();
    at_once.update(&data);
    assert_eq!(at_once.mean(), norm.mean());
    assert_eq!(at_once.std(), norm.std());
}

#[test]
fn normalizer_floors_std_and_clips() {
    let mut norm = RunningNormalizer::new(2, NormalizerConfig::default()).unwrap();
    // A constant stream has no spread: std is floored at 0.1.
    norm.update(&[3.0, -1.0].repeat(1000));
    assert!((norm.std()[0] - 0.1).abs() < 1e-6 && (norm.std()[1] - 0.1).abs() < 1e-6);
    let mut out = [0.0f32; 2];
    norm.normalize(&[3.05, -1.0], &mut out);
    assert!(
        (out[0] - 0.5).abs() < 2e-3 && out[1].abs() < 2e-3,
        "{out:?}"
    );
    norm.normalize(&[100.0, -100.0], &mut out);
    assert_eq!(out, [5.0, -5.0]);
    let custom = NormalizerConfig {
        std_floor: 1.0,
        clip: 2.0,
    };
    let mut norm = RunningNormalizer::new(1, custom).unwrap();
    norm.update(&[0.0; 100]);
    assert!((norm.std()[0] - 1.0).abs() < 1e-6);
    norm.normalize(&[1.5], &mut out[..1]);
    assert!((out[0] - 1.5).abs() < 1e-6);
    norm.normalize(&[-10.0], &mut out[..1]);
    assert_eq!(out[0], -2.0);
    norm.reset();
    assert_eq!(
        (norm.mean(), norm.std(), norm.count()),
        (&[0.0f32][..], &[1.0f32][..], 1e-2)
    );
}

// ---------------------------------------------------------------------------
// Categorical.

#[test]
fn softmax_sums_to_one_and_log_softmax_is_stable() {
    let mut rng = ChaCha8Rng::seed_from_u64(61);
    for k in [1, 3, 10] {
        let logits = uniform_vec(k, -20.0, 20.0, &mut rng);
        let mut p = vec![0.0f32; k];
        categorical::softmax(&logits, &mut p);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        assert!(p.iter().all(|&v| v >= 0.0));
    }
    let logits = [1000.0f32, -1000.0, 999.0];
    let mut ls = [0.0f32; 3];
    categorical::log_softmax(&logits, &mut ls);
    // log_softmax_0 = −ln(1 + e⁻¹), log_softmax_2 = −1 − ln(1 + e⁻¹).
    let l0 = -(1.0f64 + (-1.0f64).exp()).ln();
    assert!((ls[0] as f64 - l0).abs() < 1e-4, "{ls:?}");
    assert!((ls[2] as f64 - (l0 - 1.0)).abs() < 1e-4, "{ls:?}");
    assert!(ls[1].is_finite() && ls[1] < -1900.0);
    assert!((categorical::logsumexp(&logits) as f64 - (1000.0 - l0)).abs() < 1e-3);
    assert!((categorical::log_prob(&logits, 2) - ls[2]).abs() < 1e-6);
    assert!(categorical::cross_entropy(&logits, &[0.0, 0.0, 1.0]).is_finite());
}

#[test]
fn sampling_frequencies_match_probabilities() {
    let mut rng = ChaCha8Rng::seed_from_u64(62);
    // Unnormalized, with a zero-probability class that must never appear.
    let weights = [0.2f32, 0.0, 0.6, 0.8, 0.4];
    let total: f32 = weights.iter().sum();
    let n = 100_000;
    let mut counts = [0usize; 5];
    for _ in 0..n {
        counts[categorical::sample(&weights, &mut rng)] += 1;
    }
    assert_eq!(counts[1], 0);
    let chi2: f64 = weights
        .iter()
        .zip(&counts)
        .filter(|(&w, _)| w > 0.0)
        .map(|(&w, &c)| {
            let expected = n as f64 * (w / total) as f64;
            (c as f64 - expected).powi(2) / expected
        })
        .sum();
    // 3 degrees of freedom: P(χ² > 16.27) = 0.001.
    assert!(chi2 < 16.27, "chi-square {chi2}, counts {counts:?}");
}

// ---------------------------------------------------------------------------
// Checkpoints and validation.

#[test]
fn checkpoints_round_trip_and_reject_mismatches() {
    let mut rng = ChaCha8Rng::seed_from_u64(71);
    let mlp = Mlp::new(&[3, 4, 2], Init::NormC(1.0), &mut rng).unwrap();
    let json = serde_json::to_string(&mlp).unwrap();
    assert_eq!(serde_json::from_str::<Mlp>(&json).unwrap(), mlp);

    let bad = r#"{"sizes":[3,4,2],"params":[0.0,1.0]}"#;
    let err = serde_json::from_str::<Mlp>(bad).unwrap_err().to_string();
    assert!(err.contains("params: expected 26 values, found 2"), "{err}");
    let bad = r#"{"sizes":[3],"params":[]}"#;
    let err = serde_json::from_str::<Mlp>(bad).unwrap_err().to_string();
    assert!(err.contains("sizes"), "{err}");
    let bad = r#"{"sizes":[1,1],"params":[0.0,0.0],"extra":1}"#;
    let err = serde_json::from_str::<Mlp>(bad).unwrap_err().to_string();
    assert!(err.contains("unknown field `extra`"), "{err}");

    let mut target = Mlp::new(&[3, 4, 2], Init::Glorot, &mut rng).unwrap();
    target.copy_from(&mlp).unwrap();
    assert_eq!(target, mlp);
    let mut other = Mlp::new(&[3, 5, 2], Init::Glorot, &mut rng).unwrap();
    assert_eq!(
        other.copy_from(&mlp),
        Err(NnError::ArchitectureMismatch {
            expected: vec![3, 5, 2],
            found: vec![3, 4, 2],
        })
    );

    let mut adam = Adam::new(2, AdamConfig::default()).unwrap();
    adam.step(&mut [0.0, 0.0], &[1.0, -1.0], 0.1);
    let json = serde_json::to_string(&adam).unwrap();
    assert_eq!(serde_json::from_str::<Adam>(&json).unwrap(), adam);
    let bad = json.replace("\"v\":[", "\"v\":[0.5,");
    let err = serde_json::from_str::<Adam>(&bad).unwrap_err().to_string();
    assert!(err.contains("v: expected 2 values, found 3"), "{err}");
    let cfg: AdamConfig = toml::from_str("eps = 1e-8").unwrap();
    assert_eq!((cfg.eps, cfg.beta1), (1e-8, 0.9));
    assert!(toml::from_str::<AdamConfig>("epsilon = 1e-8").is_err());

    let mut norm = RunningNormalizer::new(2, NormalizerConfig::default()).unwrap();
    norm.update(&[1.0, 2.0, 3.0, 5.0]);
    // serde_json's default float parser may be one ulp off, so compare the
    // restored statistics rather than the raw sums.
    let back: RunningNormalizer =
        serde_json::from_str(&serde_json::to_string(&norm).unwrap()).unwrap();
    assert_eq!(
        (back.dim(), back.count(), back.config()),
        (2, norm.count(), norm.config())
    );
    for d in 0..2 {
        assert!((back.mean()[d] - norm.mean()[d]).abs() <= 1e-6 * norm.mean()[d].abs());
        assert!((back.std()[d] - norm.std()[d]).abs() <= 1e-6 * norm.std()[d]);
    }
}
