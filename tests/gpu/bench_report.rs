//! The GPU bench's report without a GPU (`bevy_ocean_dev::bench_report`): an earlier run's CSV
//! read back, the cuFFT CSV of `benches/cufft.py` merged by name and by work, and the Markdown
//! report with the methods' comparison and the fixed costs.

use bevy_ocean_dev::bench_report::{Table, ceilings_path, markdown, merge_cufft, parse_cufft};

/// What `benches/cufft.py` writes (its header, two configurations; the numbers invented).
const CUFFT: &str = "config,n,cascades,fields,batch,bytes,median_us,p95_us,gbps,copy_median_us,copy_p95_us,copy_gbps,fft_over_copy,norm,device\n\
4x512² all+foam,512,4,4,16,33554432,40.000,42.500,1677.7,25.000,26.000,2684.4,1.600,forward,NVIDIA H100 80GB HBM3\n\
1x512² all+foam,512,1,4,4,8388608,12.000,13.000,1398.1,8.000,8.500,2097.2,1.500,forward,NVIDIA H100 80GB HBM3\n";

/// A bench CSV of today's columns, two rows (the numbers invented; method 2 on GPU timestamps).
fn bench_csv() -> String {
    let header = "config,n,cascades,fields,algorithm,cascades_per_frame,updated_cascades,packed_fields,textures,dispatches,\
pass1_us,pass1_p95_us,pass2_us,pass2_p95_us,assemble_us,assemble_p95_us,mips_us,mips_p95_us,step_us,step_p95_us,step_span_us,\
wall_ms,update_cpu_ms,passes,step_only_span_us,repeat_k,repeat_step_us,method_basis,method1_us,method2_us,method_ratio,method_differs";
    let rows = [
        "4x512² all+foam,512,4,All,Stockham,0,4,4,3,12,60.0,61.0,90.0,91.0,40.0,41.0,50.0,51.0,321.0,330.0,340.0,2.0,1.0,5,280.0,8,266.0,gpu,321.0,266.0,1.2068,true",
        "4x512² all+foam rr1,512,4,All,Stockham,1,1,4,3,12,20.0,21.0,30.0,31.0,15.0,16.0,25.0,26.0,110.0,112.0,120.0,2.0,1.0,5,104.0,20,104.8,gpu,110.0,104.8,1.0496,false",
    ];
    format!("{header}\n{}\n", rows.join("\n"))
}

#[test]
fn cufft_rows_merge_by_name_then_by_work() {
    let cufft = parse_cufft(CUFFT).expect("cufft.py's CSV parses");
    assert_eq!(cufft.len(), 2);
    assert_eq!(
        (cufft[0].n, cufft[0].cascades, cufft[0].fields),
        (512, 4, 4)
    );
    assert_eq!(cufft[0].copy_us, Some(25.0));

    let mut table = Table::parse(&bench_csv()).expect("the bench's CSV parses");
    let columns = table.header.len();
    assert_eq!(merge_cufft(&mut table, &cufft), 2);
    // Columns are appended, never renamed or moved.
    assert_eq!(
        table.header[..columns],
        Table::parse(&bench_csv()).unwrap().header[..]
    );
    // By name: our two FFT passes (60 + 90 µs) against 40 µs.
    assert_eq!(table.get(0, "cufft_config"), Some("4x512² all+foam"));
    assert_eq!(table.number(0, "cufft_us"), Some(40.0));
    assert_eq!(table.number(0, "fft_us"), Some(150.0));
    assert_eq!(table.number(0, "fft_over_cufft"), Some(3.75));
    // The whole step: method 2 where measured.
    assert_eq!(table.number(0, "step_over_cufft"), Some(6.65));
    // Round-robin updates one cascade: the 1-cascade batch, by work.
    assert_eq!(table.get(1, "cufft_config"), Some("1x512² all+foam"));
    assert_eq!(table.number(1, "fft_over_cufft"), Some(4.167)); // 50 / 12, as written

    // The merged CSV reads back the same, and merging again changes nothing.
    let again = Table::parse(&table.to_csv()).unwrap();
    assert_eq!(again, table);
    let mut twice = again.clone();
    merge_cufft(&mut twice, &cufft);
    assert_eq!(twice, again);

    let md = markdown("test", &table, None);
    assert!(md.contains("| cuFFT µs | ours / cuFFT |"), "{md}");
    assert!(md.contains("| 4x512² all+foam | 5 / 12 | 321.0 (330.0) | 340.0 | 280.0 | 8 | 266.0 | 1.21 | ● | 150.0 | 40.0 | 3.75 |"), "{md}");
    // The notes explain the difference from the rows' own numbers: (340 − 280) / 5 passes.
    assert!(md.contains("12.0 µs per pass"), "{md}");
}

#[test]
fn older_bench_csvs_still_read_and_report() {
    // The H100 run of an earlier commit: none of the new columns.
    let old = include_str!("../../benches/results/h100.csv");
    let mut table = Table::parse(old).expect("an old CSV parses");
    assert!(table.rows.len() > 50);
    assert_eq!(table.get(0, "method2_us"), None);
    let cufft = parse_cufft(CUFFT).unwrap();
    let matched = merge_cufft(&mut table, &cufft);
    // 4x512² all+foam by name; its radix-2 row and the 1x512² all+foam row too (by work).
    assert!(matched >= 3, "{matched}");
    let row = (0..table.rows.len())
        .find(|&r| table.get(r, "config") == Some("4x512² all+foam"))
        .expect("the row");
    let fft = table.number(row, "pass1_us").unwrap() + table.number(row, "pass2_us").unwrap();
    let ratio = table.number(row, "fft_over_cufft").unwrap();
    assert!((ratio - fft / 40.0).abs() < 1e-3, "{ratio}");
    let ceilings = Table::parse(include_str!("../../benches/results/h100_ceilings.csv")).unwrap();
    let md = markdown("H100", &table, Some(&ceilings));
    assert!(
        md.contains("## Ceilings") && md.contains("compute_copy_gbps"),
        "{md}"
    );
    assert!(md.contains("Method 2 was not run"), "{md}");
    assert_eq!(
        ceilings_path(std::path::Path::new("benches/results/h100.csv")),
        std::path::Path::new("benches/results/h100_ceilings.csv")
    );
}

#[test]
fn malformed_csvs_are_errors_not_panics() {
    assert!(parse_cufft("").is_err());
    assert!(parse_cufft("config,n\n4x512² all+foam,512\n").is_err());
    assert!(parse_cufft("config,n,cascades,fields,median_us\nx,512,four,4,1.0\n").is_err());
    assert!(Table::parse("a,b\n1,2,3\n").is_err());
    // A quoted field (Python's csv module quotes when it must) reads without its quotes.
    let t = Table::parse("config,n\n\"4x64² h\",64\n").unwrap();
    assert_eq!(t.get(0, "config"), Some("4x64² h"));
}
