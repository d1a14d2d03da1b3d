//! Environment throughput: the same figures as `mphrl bench` (`mphrl::bench::env_benchmarks`),
//! one line per case (ratios to the reference stack: `mphrl bench --reference`). Run with
//! `cargo bench --bench env`; `MPHRL_BENCH_SECONDS` sets the measured window (default 1 s,
//! three windows per case; anything but a positive number of seconds is an error).

fn main() {
    let window = mphrl::bench::window_from_env().unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    println!("environment throughput ({})", mphrl::bench::NO_REFERENCE);
    for r in mphrl::bench::env_benchmarks(window) {
        println!("{}", r.line(None));
    }
}
