//! `cargo xtask campaigns`: the campaigns of `scenarios/campaigns/`, each run by `ftc sweep`
//! into `target/campaigns/<name>/`, and `target/campaigns/report.md` with their summaries and
//! figures. A campaign already complete in its directory is not recomputed (`ftc sweep`
//! resumes by run id); `--fresh` removes the directories first (after a code change).

use std::path::Path;

use crate::run_ftc;

/// Runs the task.
pub fn campaigns(root: &Path, args: &[String]) -> Result<(), String> {
    let fresh = args.iter().any(|a| a == "--fresh");
    let only: Option<Vec<String>> = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.split(',').map(str::to_owned).collect());
    let dir = root.join("scenarios").join("campaigns");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let out = root.join("target").join("campaigns");
    let mut report = String::from(
        "# Campaigns\n\nWritten by `cargo xtask campaigns` from `scenarios/campaigns/` (see docs/campaigns.md). \
         Each section is the summary of one `ftc sweep`; its runs are in `<name>/results.jsonl`.\n",
    );
    for file in &files {
        let name = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        if only.as_ref().is_some_and(|o| !o.contains(&name)) {
            continue;
        }
        let target = out.join(&name);
        if fresh && target.exists() {
            std::fs::remove_dir_all(&target).map_err(|e| format!("{}: {e}", target.display()))?;
        }
        eprintln!("xtask: campaign {name}");
        run_ftc(&["sweep".to_owned(), file.display().to_string(), "--out".to_owned(), target.display().to_string()])?;
        let summary = target.join("summary.md");
        let text = std::fs::read_to_string(&summary).map_err(|e| format!("{}: {e}", summary.display()))?;
        report.push('\n');
        report.push_str(&text);
        let mut figures: Vec<_> = std::fs::read_dir(target.join("figures"))
            .map_err(|e| format!("{name}/figures: {e}"))?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .collect();
        figures.sort();
        report.push_str("\nFigures (empirical distribution functions over the bounded runs):\n\n");
        for f in figures {
            report.push_str(&format!("![{name}: {f}]({name}/figures/{f})\n"));
        }
    }
    let path = out.join("report.md");
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    std::fs::write(&path, report).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("{}", path.display());
    Ok(())
}
