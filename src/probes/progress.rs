//! Progress of a long run on a terminal: drop k of N, simulated time, estimated time left;
//! silent when stderr is not a terminal (CI, tests, output piped to a file).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Duration;

/// Where progress goes.
#[derive(Debug)]
pub enum ProgressTarget {
    /// Stderr if it is a terminal, nothing otherwise (what the CLI uses).
    Auto,
    /// Nothing at all.
    Hidden,
    /// A caller-chosen indicatif target (tests render into a recording terminal).
    Draw(ProgressDrawTarget),
}

/// A progress line for a run of repeated drops:
/// `drop 3 of 15 [=====>     ] simulated 0.1250 s, elapsed 12s, about 48s left`.
/// The estimate comes from the wall time of the drops completed so far.
#[derive(Debug)]
pub struct DropProgress {
    bar: ProgressBar,
    total: u64,
    current: u64,
    /// Simulated time last reported [s].
    sim_time_s: f64,
}

impl DropProgress {
    /// Progress for `total_drops` drops on stderr when it is a terminal, silent otherwise.
    pub fn new(total_drops: u64) -> Self {
        Self::with_target(total_drops, ProgressTarget::Auto)
    }

    /// Progress for `total_drops` drops drawn to `target`.
    pub fn with_target(total_drops: u64, target: ProgressTarget) -> Self {
        let draw = match target {
            // NOTE: decided here, not left to indicatif, so "not a terminal" means no output
            // at all, whatever indicatif's own heuristics would do.
            ProgressTarget::Auto if std::io::stderr().is_terminal() => ProgressDrawTarget::stderr(),
            ProgressTarget::Auto | ProgressTarget::Hidden => ProgressDrawTarget::hidden(),
            ProgressTarget::Draw(d) => d,
        };
        let bar = ProgressBar::with_draw_target(Some(total_drops), draw);
        // The template is a constant, so a failure is a bug here, not a user error; fall back
        // to indicatif's default style rather than panic.
        if let Ok(style) =
            ProgressStyle::with_template("{prefix} [{bar:30.cyan/blue}] {msg}, elapsed {elapsed}, about {eta} left")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        let mut p = Self { bar, total: total_drops, current: 0, sim_time_s: 0.0 };
        p.redraw_text();
        p
    }

    /// True when something is being drawn.
    pub fn is_visible(&self) -> bool {
        !self.bar.is_hidden()
    }

    /// Drop `k` (1-based) has started.
    pub fn start_drop(&mut self, k: u64) {
        self.current = k;
        self.redraw_text();
        // Keeps the elapsed time moving between updates during a long drop.
        if self.is_visible() {
            self.bar.enable_steady_tick(Duration::from_millis(500));
        }
    }

    /// The run has reached simulated time `t` [s]; cheap enough to call every few hundred steps
    /// (indicatif limits redraws to a few per second).
    pub fn set_sim_time(&mut self, t: f64) {
        self.sim_time_s = t;
        self.bar.set_message(format!("simulated {t:.4} s"));
    }

    /// The current drop has ended; advances the bar and the time-left estimate.
    pub fn end_drop(&mut self) {
        self.bar.set_position(self.current.min(self.total));
    }

    /// The run is over: the line stays on screen with its final numbers.
    pub fn finish(&self) {
        self.bar.finish();
    }

    /// Drop being simulated (1-based, 0 before the first).
    pub fn current_drop(&self) -> u64 {
        self.current
    }

    /// Simulated time last reported [s].
    pub fn sim_time_s(&self) -> f64 {
        self.sim_time_s
    }

    fn redraw_text(&mut self) {
        self.bar.set_prefix(format!("drop {} of {}", self.current.max(1).min(self.total.max(1)), self.total));
        self.bar.set_message(format!("simulated {:.4} s", self.sim_time_s));
    }
}

impl Drop for DropProgress {
    fn drop(&mut self) {
        // A run that ends early (an error) leaves the line where it stopped instead of erasing it.
        if !self.bar.is_finished() {
            self.bar.abandon();
        }
    }
}
