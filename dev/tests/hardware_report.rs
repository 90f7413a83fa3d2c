//! The `hardware_report` binary: takes a results folder and writes the report on stdout (exit
//! 0, whatever is missing from the folder); a bad command line is one line on stderr and exit
//! code 2. The report's content is tested in `src/hardware_report/tests.rs`.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_hardware_report");

#[test]
fn hardware_report_writes_a_report_or_a_one_line_error() {
    let dir = std::env::temp_dir().join(format!(
        "bevy_ocean_hardware_report_bin_{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let output = Command::new(BIN).arg(&dir).output().unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(output.status.success(), "{output:?}");
    let report = String::from_utf8(output.stdout).unwrap();
    assert!(report.starts_with("# Hardware run: "), "{report}");
    assert!(report.contains("## Targets"), "{report}");
    for args in [&[][..], &["a", "b"], &["--help"], &["/nonexistent/results"]] {
        let output = Command::new(BIN).args(args).output().unwrap();
        assert_eq!(output.status.code(), Some(2), "{args:?}: {output:?}");
        let stderr = String::from_utf8(output.stderr).unwrap();
        assert!(
            stderr.starts_with("hardware_report: "),
            "{args:?}: {stderr}"
        );
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(output.stdout.is_empty(), "{args:?}");
    }
}
