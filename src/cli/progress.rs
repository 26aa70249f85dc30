//! Progress bars on stderr (indicatif): simulated time against its total and the real-time
//! factor. Hidden when stderr is not a terminal, so logs and pipes stay clean.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::time::Instant;

/// Simulated time of one run or of a whole sweep, in microseconds on the bar.
pub struct SimProgress {
    bar: ProgressBar,
    start: Instant,
    total_s: f64,
}

impl SimProgress {
    pub fn new(total_simulated_s: f64, label: &str) -> SimProgress {
        let bar = ProgressBar::with_draw_target(Some((total_simulated_s * 1e6).round().max(1.0) as u64), ProgressDrawTarget::hidden());
        if std::io::stderr().is_terminal() {
            bar.set_draw_target(ProgressDrawTarget::stderr_with_hz(10));
        }
        bar.set_style(ProgressStyle::with_template("{prefix} [{bar:32}] {msg}").unwrap().progress_chars("=> "));
        bar.set_prefix(label.to_string());
        SimProgress { bar, start: Instant::now(), total_s: total_simulated_s }
    }

    /// Add `dt_s` of simulated time (from any thread).
    pub fn advance(&self, dt_s: f64) {
        self.bar.inc((dt_s * 1e6).round().max(0.0) as u64);
        self.redraw();
    }

    /// Set the simulated time reached.
    pub fn set(&self, t_s: f64) {
        self.bar.set_position((t_s * 1e6).round().max(0.0) as u64);
        self.redraw();
    }

    /// A note after the figures (e.g. runs finished).
    pub fn note(&self, label: String) {
        self.bar.set_prefix(label);
    }

    fn redraw(&self) {
        let t = self.bar.position() as f64 * 1e-6;
        let rtf = t / self.start.elapsed().as_secs_f64().max(1e-9);
        self.bar.set_message(format!("t = {t:.4} / {} s   real-time factor {rtf:.2}", self.total_s));
    }

    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
