//! Test and benchmark support of `bevy_ocean` (not published): shared by the GPU integration
//! tests (`tests/gpu`) and the GPU benchmark (`benches/gpu`), so neither includes the other.
//!
//! - [`harness`]: headless Bevy apps on a chosen Vulkan adapter, stepped frame by frame, with
//!   render errors captured and textures read back;
//! - [`bench_report`]: the GPU bench's CSV read back, the cuFFT anchor merged into it, and its
//!   Markdown report (no GPU);
//! - [`ceilings`]: the device's copy bandwidth and the cost of an empty dispatch, and the
//!   streaming load that keeps a GPU at game clocks while timing;
//! - [`metrics`]: the simulation's output channels and their errors against the f64 reference;
//! - [`trace`]: the CPU profile of the frame from a Chrome trace (`trace_summary`);
//! - [`hardware_report`]: the report of a hardware run (`benches/hardware_run.sh`'s results
//!   folder against the targets, `hardware_report`; no GPU).

pub mod bench_report;
pub mod ceilings;
pub mod hardware_report;
pub mod harness;
pub mod metrics;
pub mod trace;
