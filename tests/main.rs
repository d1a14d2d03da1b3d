//! The integration tests, one module per area (`tests/AREA.rs`), built as one test binary:
//! with the release profile's fat LTO every test binary is a link of the whole crate and
//! Rapier, so one binary instead of thirteen cuts most of `cargo test --release`'s build.
//! `cargo test --release --test integration AREA::` runs one area.

mod common;

mod ant_fidelity;
mod cli;
mod env;
mod examples;
mod hostile;
mod layers;
mod learning;
mod maze;
mod nn;
mod pick_place;
mod render;
mod report;
mod robot;
mod signals;
mod soft_limits;
mod tensorboard;
mod vendor;
