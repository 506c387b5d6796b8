//! How the `ftc` binary shows the executor's [`Progress`]: a bar on a terminal; elsewhere (CI
//! logs, a batch scheduler's output file) a line when a phase starts, every tenth of it and
//! when it ends.

use std::io::IsTerminal;
use std::sync::Mutex;

use ftc_runner::Progress;

/// The progress display of one command.
pub struct Display {
    bar: Option<indicatif::ProgressBar>,
    /// The phase and the last tenth a line was printed for (no terminal).
    logged: Mutex<(String, u64)>,
}

impl Display {
    /// A display on stderr.
    pub fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let pb = indicatif::ProgressBar::with_draw_target(Some(0), indicatif::ProgressDrawTarget::stderr());
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{elapsed_precise} {msg:<14} [{bar:36}] {pos}/{len} · {per_sec} · ETA {eta}",
            ) {
                pb.set_style(style.progress_chars("=> "));
            }
            pb
        });
        Self { bar, logged: Mutex::new((String::new(), u64::MAX)) }
    }

    /// Shows `p`.
    pub fn show(&self, p: &Progress<'_>) {
        if let Some(bar) = &self.bar {
            if bar.length() != Some(p.total) || bar.message() != p.phase {
                bar.set_length(p.total);
                bar.set_message(p.phase.to_owned());
                bar.reset_eta();
            }
            bar.set_position(p.done);
            return;
        }
        let tenth = (p.done * 10).checked_div(p.total).unwrap_or(10);
        let Ok(mut last) = self.logged.lock() else { return };
        if last.0 != p.phase || last.1 != tenth {
            *last = (p.phase.to_owned(), tenth);
            eprintln!("ftc: {:<14} {:>6}/{:<6} ({} reused)", p.phase, p.done, p.total, p.reused);
        }
    }

    /// Clears the bar.
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
