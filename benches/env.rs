//! Environment throughput: the same figures as `mphrl bench` (`mphrl::bench::env_benchmarks`),
//! one line per case with the reference stack's figure. Run with `cargo bench --bench env`;
//! `MPHRL_BENCH_SECONDS` sets the measured window (default 1 s, three windows per case).

use std::time::Duration;

fn main() {
    let seconds = std::env::var("MPHRL_BENCH_SECONDS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .unwrap_or(1.0);
    println!("environment throughput (reference figures from research/anchors.md)");
    for r in mphrl::bench::env_benchmarks(Duration::from_secs_f64(seconds)) {
        println!("{r}");
    }
}
