//! One SPH run and the one path every run takes: [`Run`] (case, label,
//! start, averaging window, output directory; serialisable, so that a plan
//! stores its runs as they are) and [`Run::execute`], which builds the start
//! state by the one start rule ([`start_tables`]), runs [`sph::run`],
//! writes the run's files ([`files`]) and returns what was measured.
//! `roughbed sph`, every study and `roughbed run-plan` go through it.
//!
//! A run is measured one of two ways ([`Against`]): against a study's 1-D
//! reference (the metrics of docs/validation.md §1, [`crate::measure`]), or
//! on its own (`roughbed sph`: steadiness and the mid-depth shares, against
//! the case's own steady 1-D state when there is one).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use physics::Case;
use serde::{Deserialize, Serialize};

use crate::error::HarnessError;
use crate::measure::{measure, Reference, RunMetrics, RunResult};

pub mod files;

pub use files::Standalone;

/// How an SPH run starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Start {
    /// At rest: no start table (`sph::run` refuses a fresh start of a case
    /// with `sph.init = column` without one; a resumed run needs none).
    Rest,
    /// `scale` × a steady 1-D state, by the one start rule
    /// ([`start_tables`]).
    Scaled {
        /// s (-).
        scale: f64,
        /// Where the start velocity is tabulated: `None` at the 1-D nodes
        /// (the studies), `Some(n)` at n + 1 equally spaced heights from
        /// the bed level to the surface (`roughbed sph --init column`). The
        /// SPH start interpolates the table linearly, so the two tables
        /// give starts that differ between the nodes.
        samples: Option<usize>,
    },
}

impl Start {
    /// s of a scaled start, 0 at rest.
    pub fn scale(&self) -> f64 {
        match self {
            Start::Rest => 0.0,
            Start::Scaled { scale, .. } => *scale,
        }
    }
}

/// The averaging window of a run (s): averaging from `average_from`, the
/// run ends at the first step at or after `t_end`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Averaging starts here (s).
    pub average_from: f64,
    /// End time (s).
    pub t_end: f64,
}

impl Window {
    /// The window of a study run: averaging starts no earlier than the 1-D
    /// relaxation time from the start, so that agreement is earned, not
    /// inherited, and lasts the case's window `sph.t_end − sph.average_from`.
    pub fn after_relaxation(case: &Case, reference: &Reference) -> Window {
        let window = case.sph.t_end - case.sph.average_from;
        let average_from = case.sph.average_from.max(reference.relaxation_time);
        Window {
            average_from,
            t_end: average_from + window,
        }
    }
}

/// One SPH run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    /// Short label ("mixing length (default scheme)", "default d_p=0.004").
    pub label: String,
    /// The case as run: what its checkpoint holds and is checked against.
    pub case: Case,
    /// How it starts.
    pub start: Start,
    /// Its averaging window.
    pub window: Window,
    /// Directory of its files and checkpoint (`None`: no files); in a plan,
    /// relative to the plan's directory ([`Run::in_dir`]).
    pub out_dir: Option<PathBuf>,
}

impl Run {
    /// A run of a study: `case` with the window and `sph.init = column`
    /// applied (the case its checkpoint and summary hold), starting from
    /// `scale` × the reference's steady state at the 1-D nodes.
    pub fn of_study(
        label: impl Into<String>,
        case: &Case,
        scale: f64,
        window: Window,
        out_dir: Option<&str>,
    ) -> Run {
        let mut case = case.clone();
        case.sph.average_from = window.average_from;
        case.sph.t_end = window.t_end;
        case.sph.init = physics::Init::Column;
        Run {
            label: label.into(),
            case,
            start: Start::Scaled {
                scale,
                samples: None,
            },
            window,
            out_dir: out_dir.map(PathBuf::from),
        }
    }

    /// The same run with its directory under `dir` (a plan's runs are
    /// relative to the plan's directory).
    pub fn in_dir(&self, dir: &Path) -> Run {
        Run {
            out_dir: self.out_dir.as_ref().map(|d| dir.join(d)),
            ..self.clone()
        }
    }

    /// Run it against a study's reference: [`Run::execute`] with
    /// [`Against::Reference`], the result with its metrics.
    pub fn cross_check(
        &self,
        reference: &Reference,
        opts: &Options,
        progress: &mut Progress,
    ) -> Result<RunResult, HarnessError> {
        let done = self.execute(Against::Reference(reference), opts, progress)?;
        let Measured::Metrics(metrics) = done.measured else {
            unreachable!("a run against a reference is measured by its metrics")
        };
        Ok(RunResult {
            label: self.label.clone(),
            case: self.case.clone(),
            start_scale: self.start.scale(),
            average_from: self.window.average_from,
            output: done.output,
            metrics,
        })
    }

    /// Build the start state, run [`sph::run`], write the run's files into
    /// `out_dir` ([`files`]) and measure it.
    ///
    /// The start is `Start::Scaled` × the steady state of `against` (the
    /// reference's, or the case's own), by [`start_tables`]; a resumed run
    /// needs none. A run with a directory keeps its checkpoint there
    /// (written every `sph.checkpoint_every` and when stopped). The stop
    /// flag ([`Options::stop`], default [`stop_flag`]) stops it: against a
    /// reference the run then ends with [`HarnessError::Interrupted`] and
    /// only its checkpoint is written; on its own it writes its averages so
    /// far and returns with `output.interrupted`.
    pub fn execute(
        &self,
        against: Against<'_>,
        opts: &Options,
        progress: &mut Progress,
    ) -> Result<Executed, HarnessError> {
        let stop = opts.stop.clone().unwrap_or_else(stop_flag);
        if stop.load(Ordering::Relaxed) {
            return Err(HarnessError::Interrupted(self.label.clone()));
        }
        if let Some(dir) = &self.out_dir {
            create_dir(dir)?;
        }
        let resume = match opts.resume {
            Resume::Never => false,
            Resume::Always => true,
            Resume::IfUnfinished => self
                .out_dir
                .as_deref()
                .is_some_and(|d| resumable(d, &self.case)),
        };
        let (init_profile, init_turbulence) = if resume {
            (None, None)
        } else {
            self.start_state(&against)?
        };
        let vtk_dir = match (&self.out_dir, opts.vtk_every) {
            (Some(dir), Some(_)) => {
                let v = dir.join(files::VTK_DIR);
                create_dir(&v)?;
                Some(v)
            }
            _ => None,
        };
        let sph_opts = sph::RunOptions {
            init_profile,
            init_turbulence,
            t_end: Some(self.window.t_end),
            threads: opts.threads,
            thread_budget: opts.thread_budget.clone(),
            checkpoint_dir: self.out_dir.clone(),
            resume,
            stop: Some(stop),
            vtk_every: opts.vtk_every,
            vtk_dir,
            ..Default::default()
        };
        let label = &self.label;
        let output =
            sph::run(&self.case, &sph_opts, &mut |p| progress(label, p)).map_err(|source| {
                HarnessError::Sph {
                    label: label.clone(),
                    source,
                }
            })?;
        let measured = match against {
            Against::Reference(reference) => {
                if output.interrupted {
                    return Err(HarnessError::Interrupted(label.clone()));
                }
                let metrics = measure(&self.case, reference, &output, self.window.average_from)?;
                if let Some(dir) = &self.out_dir {
                    files::write_study_run(dir, self, &metrics, &output)?;
                }
                Measured::Metrics(metrics)
            }
            Against::Own(steady) => {
                let alone = Standalone::of(&self.case, steady, self.window.t_end, &output);
                if let Some(dir) = &self.out_dir {
                    files::write_standalone_run(dir, &alone, &output, opts.vtk_every)?;
                }
                Measured::Standalone(Box::new(alone))
            }
        };
        Ok(Executed { output, measured })
    }

    /// The start tables of this run ([`start_tables`]), `(None, None)` at rest.
    fn start_state(&self, against: &Against<'_>) -> Result<StartTables, HarnessError> {
        let Start::Scaled { scale, samples } = self.start else {
            return Ok((None, None));
        };
        let own;
        let (steady, turbulence) = match against {
            Against::Reference(r) => (&r.steady, &r.turbulence),
            Against::Own(Some(s)) => (*s, &self.case.turbulence),
            Against::Own(None) => {
                own = column::solve_steady(&self.case)?;
                (&own, &self.case.turbulence)
            }
        };
        let (u, k_eps) = start_tables(&self.case, steady, turbulence, scale, samples)?;
        Ok((Some(u), k_eps))
    }
}

/// What a run is measured against.
#[derive(Debug, Clone, Copy)]
pub enum Against<'a> {
    /// A study's 1-D reference: the run starts from its steady state (by
    /// [`start_tables`]) and is measured by [`measure`]; its files are
    /// those of a study run ([`files::write_study_run`]).
    Reference(&'a Reference),
    /// Nothing but the case's own steady 1-D state (`None`: none is known;
    /// a scaled start then solves it): steadiness and the mid-depth shares
    /// ([`Standalone`]); the files of `roughbed sph`
    /// ([`files::write_standalone_run`]).
    Own(Option<&'a column::Steady>),
}

/// What [`Run::execute`] returns: the SPH output and its measurement.
#[derive(Debug, Clone)]
pub struct Executed {
    /// The SPH output.
    pub output: sph::RunOutput,
    /// Its measurement, by the kind of [`Against`].
    pub measured: Measured,
}

/// The measurement of a run.
#[derive(Debug, Clone)]
pub enum Measured {
    /// Against a reference.
    Metrics(RunMetrics),
    /// On its own (boxed: it holds the case's settings).
    Standalone(Box<Standalone>),
}

/// How a run treats a checkpoint in its directory.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Resume {
    /// Continue a checkpoint of this very run (the same case, unfinished);
    /// anything else there is overwritten by a fresh run (the studies).
    #[default]
    IfUnfinished,
    /// Continue the checkpoint there; `sph::run` refuses one of another
    /// case (`roughbed sph --resume`).
    Always,
    /// Start afresh.
    Never,
}

/// How a run goes on this machine (none of it changes the result).
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// Worker threads (`None`: all).
    pub threads: Option<usize>,
    /// A thread budget the run follows between steps
    /// ([`sph::RunOptions::thread_budget`]).
    pub thread_budget: Option<Arc<AtomicUsize>>,
    /// What to do with a checkpoint in the run's directory.
    pub resume: Resume,
    /// VTK snapshot interval (s) into `out_dir/vtk` (`None`: no snapshots).
    pub vtk_every: Option<f64>,
    /// The stop flag the run polls (`None`: [`stop_flag`]).
    pub stop: Option<Arc<AtomicBool>>,
}

/// Progress callback of a run: its label and the SPH progress. `Send`, so
/// that runs can report from worker threads ([`crate::schedule::run_all`]).
pub type Progress<'a> = dyn FnMut(&str, &sph::Progress) + Send + 'a;

/// A start velocity table: (z (m), u (m/s)).
pub type VelocityTable = Vec<(f64, f64)>;

/// A start k-ε table: (z (m), k (m²/s²), ε (m²/s³)).
pub type TurbulenceTable = Vec<(f64, f64, f64)>;

/// The start tables of a run ([`start_tables`]), none at rest.
pub type StartTables = (Option<VelocityTable>, Option<TurbulenceTable>);

/// Whether a run of `case` starts from its own steady state rather than the
/// reference's (of closure `reference`): a k-ε run of another closure's
/// reference, since a k-ε start needs k and ε. The one decision of the
/// start rule, also taken by the 1-D transient of the run's own closure
/// ([`crate::measure`]).
pub fn starts_from_own_steady(case: &Case, reference: &physics::case::Turbulence) -> bool {
    case.turbulence.model == physics::TurbulenceModel::KEpsilon && case.turbulence != *reference
}

/// The start rule of every SPH run (docs/validation.md §5a): u s, k s², ε s³
/// of the steady state `steady` (of closure `turbulence`); a k-ε run whose
/// reference is another closure starts from its own steady state instead
/// ([`starts_from_own_steady`]), as the column's own k-ε spin-up does
/// (`column::Start::Scaled`). The velocity is tabulated at the 1-D nodes
/// (`samples` = None) or at `samples` + 1 equally spaced heights from the
/// bed level to the surface; k and ε at the 1-D nodes.
pub fn start_tables(
    case: &Case,
    steady: &column::Steady,
    turbulence: &physics::case::Turbulence,
    s: f64,
    samples: Option<usize>,
) -> Result<(VelocityTable, Option<TurbulenceTable>), HarnessError> {
    let own;
    let steady = if starts_from_own_steady(case, turbulence) {
        own = column::solve_steady(case)?;
        &own
    } else {
        steady
    };
    let p = &steady.profile;
    let u = match samples {
        None => p.z.iter().zip(&p.u).map(|(&z, &u)| (z, s * u)).collect(),
        Some(n) => (0..=n)
            .map(|k| {
                let z = case.bed.level + case.column_height() * k as f64 / n as f64;
                (z, s * steady.velocity_at(z))
            })
            .collect(),
    };
    let k_eps = steady.turbulence.as_ref().map(|t| {
        (0..t.z.len())
            .map(|i| (t.z[i], s * s * t.k[i], s * s * s * t.epsilon[i]))
            .collect()
    });
    Ok((u, k_eps))
}

/// The stop flag every SPH run polls unless given its own (one per
/// process; the CLI's signal handler sets it). A run stopped by it writes a
/// checkpoint into its directory; runs not yet started do not start.
pub fn stop_flag() -> Arc<AtomicBool> {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
        .clone()
}

/// Whether a run's directory holds a checkpoint of this very run (the same
/// case and start) that it has not finished.
fn resumable(dir: &Path, case: &Case) -> bool {
    if !dir.join(sph::checkpoint::FILE).is_file() {
        return false;
    }
    match sph::checkpoint::info(dir) {
        Ok(i) => i.case.hash() == case.hash() && i.t < case.sph.t_end,
        Err(_) => false,
    }
}

fn create_dir(dir: &Path) -> Result<(), HarnessError> {
    std::fs::create_dir_all(dir).map_err(|source| HarnessError::Io {
        path: dir.display().to_string(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The start rule: u s at the 1-D nodes, or at n + 1 heights from the
    /// bed level to the surface; k s² and ε s³ for k-ε, from the run's own
    /// steady state when the reference is another closure.
    #[test]
    fn the_start_rule_scales_u_k_and_epsilon() {
        let ml = Case::paper();
        let steady = column::solve_steady(&ml).unwrap();
        let (u, k_eps) = start_tables(&ml, &steady, &ml.turbulence, 0.5, None).unwrap();
        assert!(k_eps.is_none());
        assert_eq!(u.len(), steady.profile.z.len());
        for (&(z, v), (&zn, &un)) in u.iter().zip(steady.profile.z.iter().zip(&steady.profile.u)) {
            assert_eq!((z, v), (zn, 0.5 * un));
        }
        let (u, _) = start_tables(&ml, &steady, &ml.turbulence, 0.5, Some(4)).unwrap();
        assert_eq!(u.len(), 5);
        assert_eq!(u[0].0, ml.bed.level);
        assert!((u[4].0 - (ml.bed.level + ml.column_height())).abs() < 1e-15);

        let keps = ml.with_overrides(&["turbulence.model=k-epsilon"]).unwrap();
        assert!(starts_from_own_steady(&keps, &ml.turbulence));
        assert!(!starts_from_own_steady(&keps, &keps.turbulence));
        let own = column::solve_steady(&keps).unwrap();
        let (u, k_eps) = start_tables(&keps, &steady, &ml.turbulence, 0.5, None).unwrap();
        let t = own.turbulence.as_ref().unwrap();
        let k_eps = k_eps.unwrap();
        assert_eq!(u[3].1, 0.5 * own.profile.u[3]);
        assert_eq!(k_eps[2], (t.z[2], 0.25 * t.k[2], 0.125 * t.epsilon[2]));
    }

    /// A study run carries its window and start in its case, and reads back
    /// from JSON as it was written (a plan stores it so).
    #[test]
    fn a_study_run_round_trips_through_json() {
        let case = Case::bundled("laminar", &[]).unwrap().unwrap();
        let window = Window {
            average_from: 0.1,
            t_end: 0.3,
        };
        let run = Run::of_study("l", &case, 0.85, window, Some("sph-l"));
        assert_eq!(run.case.sph.t_end, 0.3);
        assert_eq!(run.case.sph.init, physics::Init::Column);
        assert_eq!(run.start.scale(), 0.85);
        let back: Run = serde_json::from_str(&serde_json::to_string(&run).unwrap()).unwrap();
        assert_eq!(back.case, run.case);
        assert_eq!((back.start, back.window), (run.start, run.window));
        assert_eq!(
            back.in_dir(Path::new("p")).out_dir,
            Some(PathBuf::from("p/sph-l"))
        );
    }
}
