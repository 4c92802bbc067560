//! Progress of long commands on stderr: a bar with ETA on a terminal, plain lines otherwise,
//! nothing with --quiet. Safe to call from several threads.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

pub struct Progress {
    bar: Option<ProgressBar>,
    quiet: bool,
    total: u64,
    done: AtomicU64,
    start: Instant,
    stage: String,
}

impl Progress {
    pub fn new(stage: &str, total: u64, quiet: bool) -> Progress {
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} ETA {eta} {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> "),
            );
            b.set_prefix(stage.to_string());
            b
        });
        Progress {
            bar,
            quiet,
            total,
            done: AtomicU64::new(0),
            start: Instant::now(),
            stage: stage.to_string(),
        }
    }

    pub fn step(&self, message: &str) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(b) = &self.bar {
            b.set_message(message.to_string());
            b.inc(1);
        } else if !self.quiet {
            let elapsed = self.start.elapsed().as_secs_f64();
            let eta = elapsed / done as f64 * self.total.saturating_sub(done) as f64;
            eprintln!(
                "{} [{done}/{}] {message} (ETA {eta:.0} s)",
                self.stage, self.total
            );
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
