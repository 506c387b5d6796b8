//! `cargo xtask stress [ARGS…]`: the hostile-input stress runner (`tools/stress`), built in
//! the test profile (overflow checks and debug assertions on) and run with 100 000 cases per
//! API family unless `--cases` says otherwise; its report goes to
//! `target/stress/report.md` unless `--report` says otherwise.

use std::path::Path;
use std::process::Command;

use crate::package::run;

pub fn stress(root: &Path, args: &[String]) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let mut extra: Vec<String> = args.to_vec();
    if !extra.iter().any(|a| a == "--cases") {
        extra.extend(["--cases".to_owned(), "100000".to_owned()]);
    }
    if !extra.iter().any(|a| a == "--report") {
        let dir = root.join("target").join("stress");
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        extra.extend(["--report".to_owned(), dir.join("report.md").display().to_string()]);
    }
    run(Command::new(cargo)
        .current_dir(root)
        .args(["run", "--quiet", "--locked", "--profile", "test", "--package", "stress", "--"])
        .args(&extra))
}
