//! The bench's report: takes the measured [`Row`]s and produces their percentiles, the Pareto
//! front of time against error, the two methods' times, the table printed as the run goes, the
//! CSV and the SVG plot.

use std::fmt::Write as _;

use bevy_ocean_dev::ceilings::Ceilings;

use crate::measure::Row;

/// Median and 95th percentile.
pub(crate) fn median_p95(mut values: Vec<f64>) -> (f64, f64) {
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    values.sort_by(f64::total_cmp);
    let at = |q: f64| values[((values.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.95))
}

/// The x axis of the plot: GPU time where timestamps measure the GPU, else wall time.
pub(crate) fn time_axis(row: &Row, timestamps: bool) -> f64 {
    if timestamps && row.step_median_us.is_finite() {
        row.step_median_us
    } else if timestamps && row.span_us.is_finite() {
        row.span_us
    } else {
        row.wall_ms * 1e3
    }
}

/// Marks the rows no other row beats in both time ([`time_axis`]) and Pareto error.
pub(crate) fn mark_pareto(rows: &mut [Row], timestamps: bool) {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (time_axis(r, timestamps), r.pareto_error))
        .collect();
    for (i, row) in rows.iter_mut().enumerate() {
        let (t, e) = points[i];
        row.pareto = !points
            .iter()
            .enumerate()
            .any(|(j, &(tj, ej))| j != i && tj <= t && ej <= e && (tj < t || ej < e));
    }
}

/// A configuration's time per step by the two methods, in µs, on one basis: GPU timestamps
/// where they measure the GPU; else wall clock (method 1: a frame with one step; method 2: the
/// marginal wall time of a step, (frame of K steps − frame of one) / (K − 1)).
#[derive(Clone, Copy, Debug)]
pub(crate) struct MethodTimes {
    /// Method 1's time per step (the plot's x axis, [`time_axis`]), µs.
    pub(crate) method1_us: f64,
    /// Method 2's time per step (NaN without method 2), µs.
    pub(crate) method2_us: f64,
    /// Method 1 / method 2.
    pub(crate) ratio: f64,
    /// The methods differ by more than 10 %.
    pub(crate) differs: bool,
    /// Method 2's step from the wall clock, µs (NaN without method 2).
    pub(crate) wall_step_us: f64,
}

/// Threshold of [`MethodTimes::differs`].
pub(crate) const METHODS_DIFFER: f64 = 0.10;

/// The two methods' times of a row and their ratio.
pub(crate) fn method_times(row: &Row, timestamps: bool) -> MethodTimes {
    let method1_us = time_axis(row, timestamps);
    let wall_step_us = row.repeated.map_or(f64::NAN, |r| {
        if r.k > 1 {
            (r.wall_ms - row.step_only_wall_ms) / f64::from(r.k - 1) * 1e3
        } else {
            r.wall_ms * 1e3
        }
    });
    let method2_us = match row.repeated {
        Some(r) if timestamps => r.span_us / f64::from(r.k),
        Some(_) => wall_step_us,
        None => f64::NAN,
    };
    let ratio = method1_us / method2_us;
    MethodTimes {
        method1_us,
        method2_us,
        ratio,
        differs: ratio.is_finite() && (ratio - 1.0).abs() > METHODS_DIFFER,
        wall_step_us,
    }
}

/// Prints the header of the table a run prints as it goes, one row per configuration.
pub(crate) fn print_table_header() {
    println!(
        "{:<30} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9} {:>9} {:>9} {:>4} {:>9} {:>6} {:>9} {:>9} {:>9} {:>9}",
        "config",
        "pass1 µs",
        "pass2 µs",
        "asm µs",
        "mips µs",
        "foam µs",
        "step µs",
        "p95 µs",
        "span µs",
        "only µs",
        "wall ms",
        "K",
        "m2 µs",
        "m1/m2",
        "num L2",
        "Hs err",
        "mss err",
        "disp err"
    );
}

/// Prints a configuration's row of the table: the per-pass, step, span and wall times (method
/// 1), method 2's K and time per step, the methods' ratio (`!`: they differ by more than
/// [`METHODS_DIFFER`]), the numerical error, the H_s, slope and dispersion errors.
pub(crate) fn print_table_row(row: &Row, timestamps: bool) {
    let e = &row.errors;
    let methods = method_times(row, timestamps);
    println!(
        "{:<30} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>9.1} {:>10.1} {:>9.1} {:>9.1} {:>9.1} {:>9.2} {:>4} {:>9.1} {:>6.2}{} {:>9.1e} {:>9.4} {:>9.4} {:>9.1e}",
        row.config.name(),
        row.pass_median_us[0],
        row.pass_median_us[1],
        row.pass_median_us[2],
        row.pass_median_us[3],
        row.pass_median_us[4],
        row.step_median_us,
        row.step_p95_us,
        row.span_us,
        row.step_only_span_us,
        row.wall_ms,
        row.repeated.map_or("-".into(), |r| r.k.to_string()),
        methods.method2_us,
        methods.ratio,
        if methods.differs { "!" } else { " " },
        e.numerical,
        (e.hs_gpu - e.hs_continuous).abs() / e.hs_continuous,
        (e.mss_gpu - e.mss_continuous).abs() / e.mss_continuous,
        row.dispersion.0,
    );
}

/// The copy bandwidth the passes are compared with: the faster of the buffer copy (copy engine,
/// wall clock) and the compute copy (timestamps), GB/s.
pub(crate) fn bandwidth_ceiling(ceilings: &Ceilings) -> f64 {
    ceilings
        .copy_gbps
        .max(ceilings.kernel_copy_gbps.unwrap_or(0.0))
}

/// The bench's CSV. Columns are only ever appended (older readers find theirs where they were);
/// `step_us` is method 1's step (the sum of the pass spans, the foam pass included); the
/// `*_gbps` and `*_ratio` columns use one step's bytes and one step's time.
pub(crate) fn csv(rows: &[Row], ceilings: &Ceilings, timestamps: bool) -> String {
    let ceiling = bandwidth_ceiling(ceilings);
    let mut out = String::from(
        "config,n,cascades,fields,algorithm,cascades_per_frame,updated_cascades,packed_fields,textures,dispatches,\
         pass1_us,pass1_p95_us,pass2_us,pass2_p95_us,assemble_us,assemble_p95_us,mips_us,mips_p95_us,\
         step_us,step_p95_us,step_span_us,wall_ms,update_cpu_ms,pass1_gbps,pass2_gbps,assemble_gbps,mips_gbps,\
         pass1_copy_ratio,pass2_copy_ratio,assemble_copy_ratio,mips_copy_ratio,minimum_mb,minimum_time_ratio,\
         numerical_l2,field_loss,hs_gpu_m,hs_expected_m,hs_continuous_m,mss_gpu,mss_continuous,\
         dispersion_error,dispersion_error_quantised,pareto_error,pareto,\
         passes,foam_us,foam_p95_us,step_only_span_us,step_only_wall_ms,repeat_k,repeat_span_us,\
         repeat_span_p95_us,repeat_wall_ms,repeat_step_us,repeat_wall_step_us,method_basis,method1_us,\
         method2_us,method_ratio,method_differs,step_mb,step_gbps,repeat_step_gbps,\
         repeat_minimum_time_ratio,foam_mb,foam_gbps\n",
    );
    for r in rows {
        let c = &r.config;
        let _ = write!(
            out,
            "{},{},{},{:?},{:?},{},{},{},{},{},",
            r.config.name(),
            c.n,
            c.cascades,
            c.fields,
            c.algorithm,
            c.cascades_per_frame,
            r.stats.cascades,
            r.stats.fields,
            r.stats.textures,
            r.stats.dispatches
        );
        for i in 0..4 {
            let _ = write!(out, "{:.2},{:.2},", r.pass_median_us[i], r.pass_p95_us[i]);
        }
        let _ = write!(
            out,
            "{:.2},{:.2},{:.2},{:.3},{:.3},",
            r.step_median_us, r.step_p95_us, r.span_us, r.wall_ms, r.update_ms
        );
        let gbps: Vec<f64> = (0..4)
            .map(|i| r.bytes[i] / (r.pass_median_us[i] * 1e-6) / 1e9)
            .collect();
        for g in &gbps {
            let _ = write!(out, "{g:.1},");
        }
        for g in &gbps {
            let _ = write!(out, "{:.3},", g / ceiling);
        }
        let minimum_us = r.minimum_bytes / (ceiling * 1e9) * 1e6;
        let _ = write!(
            out,
            "{:.3},{:.3},{:.3e},{:.4},{:.4},{:.4},{:.4},{:.6},{:.6},{:.3e},{:.3e},{:.4e},{},",
            r.minimum_bytes / 1e6,
            r.step_median_us / minimum_us,
            r.errors.numerical,
            r.errors.field_loss,
            r.errors.hs_gpu,
            r.errors.hs_expected,
            r.errors.hs_continuous,
            r.errors.mss_gpu,
            r.errors.mss_continuous,
            r.dispersion.0,
            r.dispersion.1,
            r.pareto_error,
            r.pareto
        );
        // Appended columns: foam, the step span without per-pass spans, method 2, the methods'
        // ratio, and bandwidth over a whole step.
        let methods = method_times(r, timestamps);
        let step_bytes: f64 = r.bytes.iter().sum();
        let repeated = r.repeated;
        let _ = writeln!(
            out,
            "{},{:.2},{:.2},{:.2},{:.3},{},{:.2},{:.2},{:.3},{:.3},{:.2},{},{:.2},{:.3},{:.4},{},{:.3},{:.1},{:.1},{:.3},{:.3},{:.1}",
            r.stats.passes,
            r.pass_median_us[4],
            r.pass_p95_us[4],
            r.step_only_span_us,
            r.step_only_wall_ms,
            repeated.map_or(String::new(), |r| r.k.to_string()),
            repeated.map_or(f64::NAN, |r| r.span_us),
            repeated.map_or(f64::NAN, |r| r.span_p95_us),
            repeated.map_or(f64::NAN, |r| r.wall_ms),
            repeated.map_or(f64::NAN, |r| r.span_us / f64::from(r.k)),
            methods.wall_step_us,
            if timestamps { "gpu" } else { "wall" },
            methods.method1_us,
            methods.method2_us,
            methods.ratio,
            methods.differs,
            step_bytes / 1e6,
            step_bytes / (methods.method1_us * 1e-6) / 1e9,
            step_bytes / (methods.method2_us * 1e-6) / 1e9,
            methods.method2_us / minimum_us,
            r.bytes[4] / 1e6,
            r.bytes[4] / (r.pass_median_us[4] * 1e-6) / 1e9,
        );
    }
    out
}

/// A log–log scatter of time against error; non-dominated configurations in red, joined.
pub(crate) fn svg(rows: &[Row], timestamps: bool, title: &str) -> String {
    let (width, height, margin) = (960.0, 640.0, 80.0);
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (time_axis(r, timestamps).max(1e-3), r.pareto_error.max(1e-7)))
        .collect();
    let (mut tx0, mut tx1) = (f64::MAX, f64::MIN);
    let (mut ey0, mut ey1) = (f64::MAX, f64::MIN);
    for &(t, e) in &points {
        tx0 = tx0.min(t.log10());
        tx1 = tx1.max(t.log10());
        ey0 = ey0.min(e.log10());
        ey1 = ey1.max(e.log10());
    }
    let (tx0, tx1) = (tx0.floor(), tx1.ceil().max(tx0.floor() + 1.0));
    let (ey0, ey1) = (ey0.floor(), ey1.ceil().max(ey0.floor() + 1.0));
    let x = |t: f64| margin + (t.log10() - tx0) / (tx1 - tx0) * (width - 2.0 * margin);
    let y = |e: f64| height - margin - (e.log10() - ey0) / (ey1 - ey0) * (height - 2.0 * margin);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width}\" height=\"{height}\" font-family=\"sans-serif\" font-size=\"11\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">{title}</text>\n",
        width / 2.0
    );
    for decade in tx0 as i32..=tx1 as i32 {
        let px = x(10f64.powi(decade));
        let _ = writeln!(
            s,
            "<line x1=\"{px}\" y1=\"{margin}\" x2=\"{px}\" y2=\"{}\" stroke=\"#ddd\"/><text x=\"{px}\" y=\"{}\" text-anchor=\"middle\">10^{decade} µs</text>",
            height - margin,
            height - margin + 18.0
        );
    }
    for decade in ey0 as i32..=ey1 as i32 {
        let py = y(10f64.powi(decade));
        let _ = writeln!(
            s,
            "<line x1=\"{margin}\" y1=\"{py}\" x2=\"{}\" y2=\"{py}\" stroke=\"#ddd\"/><text x=\"{}\" y=\"{py}\" text-anchor=\"end\">10^{decade}</text>",
            width - margin,
            margin - 6.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{} per step (log)</text>\n\
         <text x=\"20\" y=\"{}\" transform=\"rotate(-90 20 {})\" text-anchor=\"middle\">error: max(H_s, mean-square slope, field-set loss), relative (log)</text>",
        width / 2.0,
        height - 30.0,
        if timestamps { "GPU time" } else { "wall time" },
        height / 2.0,
        height / 2.0
    );
    let mut front: Vec<(f64, f64)> = rows
        .iter()
        .zip(&points)
        .filter(|(r, _)| r.pareto)
        .map(|(_, &p)| p)
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let path: Vec<String> = front
        .iter()
        .map(|&(t, e)| format!("{:.1},{:.1}", x(t), y(e)))
        .collect();
    let _ = writeln!(
        s,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#c00\" stroke-width=\"1.5\"/>",
        path.join(" ")
    );
    for (row, &(t, e)) in rows.iter().zip(&points) {
        let (colour, radius) = if row.pareto {
            ("#c00", 4.5)
        } else {
            ("#357", 3.0)
        };
        let _ = writeln!(
            s,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{radius}\" fill=\"{colour}\"><title>{}: {t:.1} µs, {e:.2e}</title></circle>",
            x(t),
            y(e),
            row.config.name()
        );
        if row.pareto {
            let _ = writeln!(
                s,
                "<text x=\"{:.1}\" y=\"{:.1}\" fill=\"#c00\">{}</text>",
                x(t) + 6.0,
                y(e) - 6.0,
                row.config.name()
            );
        }
    }
    s.push_str("</svg>\n");
    s
}
