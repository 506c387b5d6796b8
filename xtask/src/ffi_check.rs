//! `cargo xtask ffi-check`: the C ABI against the Rust run, bit for bit.
//!
//! Builds `smc-ftc-ffi` (release, static library), writes the trace of 1 s of the §6.4
//! scenario started on the reference (`ftc run scenarios/paper/faults_on_reference.toml`,
//! every sample), compiles `crates/smc-ftc-ffi/c/check_against_trace.c` with the system C
//! compiler (`$CC`, else `cc`; strict C11 warnings as errors) and runs it: it steps the
//! scenario's controller through the C ABI against the trace and fails on any torque whose
//! bits differ from the Rust run's.

use std::path::Path;
use std::process::Command;

use crate::package::run;

const SCENARIO: &str = "scenarios/paper/faults_on_reference.toml";
const MODEL: &str = "puma560-akb-explicit";
const TS: &str = "1e-3";

pub fn ffi_check(root: &Path, args: &[String]) -> Result<(), String> {
    if let Some(a) = args.first() {
        return Err(format!("unknown argument `{a}` (usage: cargo xtask ffi-check)"));
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    println!("== the library (release)");
    run(Command::new(&cargo).current_dir(root).args(["build", "--release", "--locked", "--package", "smc-ftc-ffi"]))?;
    let out = root.join("target").join("ffi-check");
    let trace_dir = out.join("run");
    println!("== the Rust run: 1 s of {SCENARIO}");
    crate::run_ftc(&[
        "run".to_owned(),
        SCENARIO.to_owned(),
        "--set".to_owned(),
        "simulation.horizon=1".to_owned(),
        "--set".to_owned(),
        "output.trace_stride=1".to_owned(),
        "--out".to_owned(),
        trace_dir.display().to_string(),
    ])?;
    println!("== the C program");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let exe = out.join("check_against_trace");
    let ffi = root.join("crates").join("smc-ftc-ffi");
    run(Command::new(&cc)
        .args(["-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-I"])
        .arg(ffi.join("include"))
        .arg(ffi.join("c").join("check_against_trace.c"))
        .arg(root.join("target").join("release").join("libsmc_ftc_ffi.a"))
        // The system libraries Rust's standard library needs (`--print native-static-libs`).
        .args(["-lgcc_s", "-lutil", "-lrt", "-lpthread", "-lm", "-ldl", "-lc", "-o"])
        .arg(&exe))?;
    run(Command::new(&exe).arg(root.join(SCENARIO)).arg(trace_dir.join("trace.csv")).args([MODEL, TS]))
}
