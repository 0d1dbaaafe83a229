//! The study's report from the runs of a plan: the same function for the
//! in-process study and for `roughbed collect`.

use std::path::Path;

use super::{load_results, plan_dir, PlanError, Study, StudyPlan};
use crate::error::HarnessError;
use crate::measure::{Reference, RunResult};
use crate::run::Progress;
use crate::studies::{converge, sweep, verify};

/// The report of a study: the outcome of the study's own function.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// [`verify::verify`] (boxed: it holds the runs and the reference).
    Verify(Box<verify::VerifyOutcome>),
    /// [`converge::converge`].
    Converge(converge::ConvergeOutcome),
    /// [`sweep::sweep`].
    Sweep(sweep::SweepOutcome),
}

impl Outcome {
    /// One line per failed gate (the study exits 4 with them; the sweep has none).
    pub fn reasons(&self) -> Vec<String> {
        match self {
            Outcome::Verify(o) => o.reasons(),
            Outcome::Converge(o) => o.reasons(),
            Outcome::Sweep(_) => Vec::new(),
        }
    }
}

/// The study's report from its runs (in plan order), written into `dir`:
/// report.md, summary.json and the figures. `wall_seconds` is the wall
/// time of an in-process study; `None` for runs that went separately
/// (the report then gives the sum of the runs' wall times).
pub fn collect(
    plan: &StudyPlan,
    dir: &Path,
    reference: &Reference,
    runs: &[RunResult],
    wall_seconds: Option<f64>,
) -> Result<Outcome, HarnessError> {
    Ok(match &plan.study {
        Study::Verify {
            case,
            quick,
            start_scale,
        } => Outcome::Verify(Box::new(verify::collect(&verify::Collected {
            case,
            quick: *quick,
            start_scale: *start_scale,
            out_dir: dir,
            reference,
            runs,
            wall_seconds,
        })?)),
        Study::Converge {
            case,
            spacings,
            schemes,
            start_scale,
        } => Outcome::Converge(converge::collect(
            case,
            spacings,
            schemes,
            *start_scale,
            dir,
            runs,
        )?),
        Study::Sweep {
            case,
            closures,
            sph,
            start_scale: _,
        } => Outcome::Sweep(sweep::collect(case, closures, *sph, dir, reference, runs)?),
    })
}

impl StudyPlan {
    /// The whole study in this process: every run side by side
    /// ([`StudyPlan::run_here`]) against `reference` (the one the plan was
    /// made with), then [`collect`] into `dir`; the report's wall time is
    /// counted from `started`.
    pub fn run_and_collect(
        &self,
        reference: &Reference,
        dir: &Path,
        threads: Option<usize>,
        started: std::time::Instant,
        progress: &mut Progress,
    ) -> Result<Outcome, HarnessError> {
        let runs = self.run_here(reference, dir, threads, progress)?;
        let wall_seconds = started.elapsed().as_secs_f64();
        collect(self, dir, reference, &runs, Some(wall_seconds))
    }
}

/// Collect a plan file whose runs went separately ([`run_index`](super::run_index)): load
/// the plan and every result, solve the reference, make the report in the
/// plan's directory.
pub fn collect_file(plan_file: &Path) -> Result<Outcome, PlanError> {
    let (plan, hash) = StudyPlan::load(plan_file)?;
    let dir = plan_dir(plan_file);
    let runs = load_results(&plan, &hash, &dir)?;
    let reference = plan.reference.solve()?;
    Ok(collect(&plan, &dir, &reference, &runs, None)?)
}
