//! Progress of long runs: a bar with ETA on a terminal, plain lines otherwise (logs, CI).

use std::io::IsTerminal;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};

pub struct Progress {
    bar: Option<ProgressBar>,
    total: u64,
    done: u64,
    start: Instant,
    stage: String,
}

impl Progress {
    pub fn new(stage: &str, total: u64) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template(
                    "{prefix:>12} [{bar:30}] {pos}/{len} {elapsed_precise} ETA {eta} {msg}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b.set_prefix(stage.to_string());
            b
        });
        Progress {
            bar,
            total,
            done: 0,
            start: Instant::now(),
            stage: stage.to_string(),
        }
    }

    /// One more step done, with a line saying what.
    pub fn step(&mut self, message: &str) {
        self.done += 1;
        match &self.bar {
            Some(b) => {
                b.set_message(message.to_string());
                b.inc(1);
            }
            None => {
                let elapsed = self.start.elapsed().as_secs_f64();
                let eta =
                    elapsed / self.done as f64 * (self.total - self.done.min(self.total)) as f64;
                eprintln!(
                    "{} [{}/{}] {message} (elapsed {elapsed:.0} s, ETA {eta:.0} s)",
                    self.stage, self.done, self.total
                );
            }
        }
    }

    pub fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
        eprintln!(
            "{}: {} done in {:.1} s",
            self.stage,
            self.done,
            self.start.elapsed().as_secs_f64()
        );
    }
}
