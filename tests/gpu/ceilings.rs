//! The device's ceilings (`bevy_ocean_dev::ceilings`) measure and the benchmark's load runs.

use bevy_ocean_dev::{
    ceilings::{Ceilings, GpuLoad, measure},
    harness::GpuApp,
};

#[test]
fn copy_bandwidth_and_empty_dispatch_ceilings() {
    let app = GpuApp::new(|_| {});
    let Ceilings {
        bytes,
        copy_gbps: copy_bandwidth,
        kernel_copy_gbps,
        empty_dispatch_us,
        dispatch_costs,
    } = measure(&app);
    let info = app.adapter_info();
    println!(
        "ceilings on {} ({}): buffer copy {:.0} GB/s ({} MiB, read + write); compute vec4 copy {}; empty dispatch {}",
        info.name,
        info.driver_info,
        copy_bandwidth,
        bytes >> 20,
        kernel_copy_gbps.map_or("not measured".into(), |g| format!("{g:.0} GB/s")),
        empty_dispatch_us.map_or("not measured".into(), |us| format!("{us:.2} µs")),
    );
    if let Some(costs) = &dispatch_costs {
        println!("fixed cost per dispatch: {}", costs.summary());
    }
    assert!(copy_bandwidth.is_finite() && copy_bandwidth > 0.0);
    // The benchmark's clock-keeping load runs cleanly.
    GpuLoad::new(&app, 1 << 20).submit(3);
    app.wait_idle();
    assert!(app.render_errors().is_empty(), "{:?}", app.render_errors());
    let costs = dispatch_costs
        .iter()
        .flat_map(|c| c.columns().map(|(_, _, us)| us));
    for value in [kernel_copy_gbps, empty_dispatch_us]
        .into_iter()
        .chain(costs)
        .flatten()
    {
        assert!(value.is_finite() && value >= 0.0, "{value}");
    }
}
