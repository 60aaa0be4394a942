//! Progress: a bar on a terminal, periodic log lines otherwise.

use colony_core::run::{Observer, Progress};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

pub struct ProgressReporter {
    bar: Option<ProgressBar>,
    last_log: Instant,
}

impl ProgressReporter {
    pub fn new(total: u64, start: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            // The message first and the bar filling the rest of the line, so the line never
            // wraps on an 80-column terminal; one text holds all numbers, so they agree.
            b.set_style(
                ProgressStyle::with_template("{msg} {wide_bar}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b.set_position(start);
            b
        });
        ProgressReporter {
            bar,
            last_log: Instant::now(),
        }
    }
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

fn fmt_eta(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s as u64;
    format!("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

/// One progress line of at most about 60 characters.
pub fn line(p: &Progress) -> String {
    let t_total = colony_runner::progress::t_ka_at_end(p);
    format!(
        "t·k_a {:.3}/{:.3}  {} cells  {:.1e} p-steps/s  left {}",
        p.t_ka,
        t_total,
        p.cells,
        p.particle_steps_per_s,
        fmt_eta(p.eta_s)
    )
}

impl Observer for ProgressReporter {
    fn next_wanted(&self, _step: u64) -> u64 {
        u64::MAX
    }
    fn progress(&mut self, p: &Progress) {
        match &self.bar {
            Some(b) => {
                // The message holds the numbers; the bar lagging by one update is invisible.
                b.set_message(line(p));
                b.set_position(p.step);
            }
            None => {
                // Every 10 s; the run's own summary line says the end.
                if self.last_log.elapsed().as_secs_f64() > 10.0 && p.step < p.total_steps {
                    self.last_log = Instant::now();
                    eprintln!("step {}/{}  {}", p.step, p.total_steps, line(p));
                }
            }
        }
    }
}
