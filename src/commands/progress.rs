//! Progress bars for SPH runs (indicatif), shared by `sph`, `verify`,
//! `converge` and `sweep`. Off when stderr is not a terminal or with --quiet.

use std::collections::HashMap;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};

use super::Verbosity;

/// One bar per labelled run; each call updates the bar of its label.
pub struct SphBars {
    enabled: bool,
    verbose: bool,
    multi: MultiProgress,
    bars: HashMap<String, ProgressBar>,
    q_ref: Option<f64>,
}

impl SphBars {
    pub fn new(v: Verbosity) -> SphBars {
        SphBars {
            enabled: v.progress_bars(),
            verbose: v == Verbosity::Verbose,
            multi: MultiProgress::new(),
            bars: HashMap::new(),
            q_ref: None,
        }
    }

    /// Also show q as a fraction of this reference discharge (the 1-D q).
    pub fn with_reference(mut self, q: Option<f64>) -> SphBars {
        self.q_ref = q;
        self
    }

    /// Update (creating if needed) the bar of `label`.
    pub fn update(&mut self, label: &str, p: &sph::Progress) {
        if !self.enabled {
            if self.verbose {
                eprintln!(
                    "[{label}] t = {:.3}/{:.3} s, step {}, q = {:.5e} m²/s, {:.2e} particle-steps/s",
                    p.t, p.t_end, p.step, p.q, p.particle_steps_per_second
                );
            }
            return;
        }
        let bar = self.bars.entry(label.to_string()).or_insert_with(|| {
            let b = self.multi.add(ProgressBar::new(1000));
            b.set_style(
                // `wide_msg` takes what the terminal width leaves (no line
                // longer than the terminal); the bar itself is 20 wide
                ProgressStyle::with_template("{prefix} [{bar:20}] {elapsed}/eta {eta} {wide_msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b.set_prefix(label.to_string());
            b
        });
        bar.set_position((1000.0 * p.t / p.t_end.max(1e-12)).clamp(0.0, 1000.0) as u64);
        let rel = self
            .q_ref
            .map_or(String::new(), |q| format!(" ({:.3} of 1-D)", p.q / q));
        bar.set_message(format!(
            "t {:.2}/{:.2} s, q {:.3e} m²/s{rel}, {:.2} M p-steps/s",
            p.t,
            p.t_end,
            p.q,
            p.particle_steps_per_second / 1e6
        ));
    }

    /// Remove all bars from the terminal (where they stopped, not jumping to
    /// 100 % on an interrupted run), so that what is printed next starts on
    /// a line of its own.
    pub fn finish(&mut self) {
        for b in self.bars.values() {
            b.finish_and_clear();
        }
        let _ = self.multi.clear();
    }
}
