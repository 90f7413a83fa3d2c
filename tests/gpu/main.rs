//! GPU integration tests, all in one binary (every test binary links all of Bevy).
//!
//! Runs on whatever Vulkan adapter the harness picks: a real GPU if present, Mesa's lavapipe
//! otherwise (CI). `BEVY_OCEAN_TEST_ADAPTER=<name substring>` forces one. The harness is
//! `bevy_ocean_dev::harness` (shared with the GPU benchmark); the bake, demo and inspector
//! examples test themselves (`test = true`, Cargo.toml).

mod bench_report;
mod brdf;
mod ceilings;
mod debug_texture;
mod foam;
mod harness_tests;
mod precision;
mod probe;
mod query;
mod render;
mod simulation;
#[cfg(feature = "spray")]
mod spray;
mod stress;
mod views;
