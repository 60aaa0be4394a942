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
    pub fn new(total: u64) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        ProgressReporter {
            bar,
            last_log: Instant::now(),
        }
    }
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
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

impl Observer for ProgressReporter {
    fn progress(&mut self, p: &Progress) {
        let msg = format!(
            "t·k_a {:.3}  cells {}  {:.2e} particle-steps/s  left {}",
            p.t_ka,
            p.cells,
            p.particle_steps_per_s,
            fmt_eta(p.eta_s)
        );
        match &self.bar {
            Some(b) => {
                b.set_position(p.step);
                b.set_message(msg);
            }
            None => {
                if self.last_log.elapsed().as_secs_f64() > 10.0 || p.step == p.total_steps {
                    self.last_log = Instant::now();
                    eprintln!("step {}/{}  {msg}", p.step, p.total_steps);
                }
            }
        }
    }
}
