//! GPU integration tests, all in one binary (every test binary links all of Bevy).
//!
//! Runs on whatever Vulkan adapter the harness picks: a real GPU if present, Mesa's lavapipe
//! otherwise (CI). `BEVY_OCEAN_TEST_ADAPTER=<name substring>` forces one. See `harness.rs`.

mod bake;
mod brdf;
mod ceilings;
mod debug_texture;
mod demo;
mod harness;
mod harness_tests;
mod probe;
mod query;
mod render;
mod simulation;
