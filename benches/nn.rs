//! Timings of the `nn` hot paths: acting (`forward_one`), a minibatch update
//! (forward + backward), an Adam step, and tanh. Run with
//! `cargo bench --bench nn`; prints one line per case.

use std::hint::black_box;
use std::time::Duration;

use mphrl::bench::measure;
use mphrl::env::{AntMaze, AntMazeConfig, Env};
use mphrl::nn::{tanh, Adam, AdamConfig, Init, Mlp, MlpCache, MlpWorkspace};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Time per call of `f`, by `mphrl::bench::measure` (median of three 0.3 s windows after
/// a warm-up), calling it `iters` times per timed item so the clock is read rarely;
/// printed as `name: value unit`.
fn bench(name: &str, iters: usize, mut f: impl FnMut()) {
    let rate = measure(Duration::from_millis(300), || {
        for _ in 0..iters {
            f();
        }
        iters
    });
    let per_call = 1.0 / rate;
    if per_call < 1e-6 {
        println!("{name}: {:.1} ns", per_call * 1e9);
    } else {
        println!("{name}: {:.1} µs", per_call * 1e6);
    }
}

fn main() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // The ant maze's observation and action sizes.
    let env = AntMaze::new(mphrl::bench::bench_maze(), AntMazeConfig::default());
    let (obs, act, batch) = (env.observation_dim(), env.action_dim(), 4096);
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
            1,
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
                    black_box(&params);
                },
            );
        }
    }

    // Both tanh cases start every call from the same 4096 inputs in [-6, 6].
    let input: Vec<f32> = (0..4096).map(|i| -6.0 + 12.0 * i as f32 / 4096.0).collect();
    let mut v = input.clone();
    bench("fast tanh, 4096 values", 2_000, || {
        v.copy_from_slice(black_box(&input));
        tanh::tanh_in_place(&mut v);
        black_box(&v);
    });
    bench("f32::tanh, 4096 values", 2_000, || {
        v.copy_from_slice(black_box(&input));
        for x in v.iter_mut() {
            *x = x.tanh();
        }
        black_box(&v);
    });
}
