//! Timings of the `nn` hot paths: acting (`forward_one`), a minibatch update
//! (forward + backward), an Adam step, and tanh. Run with
//! `cargo bench --bench nn`; prints one line per case.

use std::hint::black_box;
use std::time::Instant;

use mphrl::nn::{tanh, Adam, AdamConfig, Init, Mlp, MlpCache, MlpWorkspace};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Median over `runs` timed runs (after one warm-up run) of the time per
/// call of `f`, with `iters` calls per run; printed as `name: value unit`.
fn bench(name: &str, iters: usize, mut f: impl FnMut()) {
    const RUNS: usize = 7;
    let mut per_call = [0.0f64; RUNS + 1];
    for t in &mut per_call {
        let start = Instant::now();
        for _ in 0..iters {
            f();
        }
        *t = start.elapsed().as_secs_f64() / iters as f64;
    }
    let runs = &mut per_call[1..];
    runs.sort_by(f64::total_cmp);
    let median = runs[RUNS / 2];
    if median < 1e-6 {
        println!("{name}: {:.1} ns", median * 1e9);
    } else {
        println!("{name}: {:.1} µs", median * 1e6);
    }
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let (obs, act, batch) = (121, 8, 4096);
    for hidden in [64, 16] {
        let mlp = Mlp::new(&[obs, hidden, hidden, act], Init::NormC(1.0), &mut rng).unwrap();
        let x: Vec<f32> = (0..obs).map(|_| rng.random_range(-2.0..2.0)).collect();
        let mut ws = MlpWorkspace::new(&mlp);
        let mut out = vec![0.0f32; act];
        bench(
            &format!("forward_one {obs}-{hidden}-{hidden}-{act}"),
            20_000,
            || {
                mlp.forward_one(black_box(&x), &mut ws, &mut out);
                black_box(&out);
            },
        );

        let xb = DMatrix::from_fn(obs, batch, |_, _| rng.random_range(-2.0f32..2.0));
        let d_out = DMatrix::from_fn(act, batch, |_, _| rng.random_range(-1.0f32..1.0));
        let mut cache = MlpCache::default();
        let mut grad = vec![0.0f32; mlp.num_params()];
        bench(
            &format!("forward+backward {obs}-{hidden}-{hidden}-{act}, batch {batch}"),
            20,
            || {
                mlp.forward(black_box(&xb), &mut cache);
                mlp.backward(&mut cache, &d_out, &mut grad, None);
                black_box(&grad);
            },
        );

        if hidden == 64 {
            let mut params = mlp.params().to_vec();
            let mut adam = Adam::new(params.len(), AdamConfig::default()).unwrap();
            bench(
                &format!("Adam step, {} params", params.len()),
                2_000,
                || {
                    adam.step(&mut params, black_box(&grad), 1e-9);
                },
            );
        }
    }

    let mut v: Vec<f32> = (0..4096).map(|i| -6.0 + 12.0 * i as f32 / 4096.0).collect();
    bench("fast tanh, 4096 values", 2_000, || {
        tanh::tanh_in_place(black_box(&mut v));
    });
    bench("f32::tanh, 4096 values", 2_000, || {
        for x in black_box(&mut v).iter_mut() {
            *x = x.tanh();
        }
    });
}
