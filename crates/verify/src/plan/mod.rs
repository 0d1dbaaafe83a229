//! Study plans (docs/usage.md §3.2): every study is plan → runs → collect.
//! The plan ([`StudyPlan`]) holds the independent SPH runs as they are
//! ([`Run`]: fully resolved case, label, start, averaging window and output
//! directory), and everything [`collect`] needs to make the study's report.
//! In one process the runs go through [`crate::schedule::run_all`]; for a
//! batch system the plan is a file (`plan.json`), each run is one process
//! ([`run_index`], e.g. one task of a job array) writing its result next to
//! the plan, and [`load_results`] + [`collect`] make the same report as the
//! in-process study: the SPH result does not depend on where or with how
//! many threads a run goes, and a result file stores the run's output
//! bit-exactly (finite numbers through serde_json's `float_roundtrip`, NaN
//! as `null`, [`physics::json`]).
//!
//! Files, all relative to the plan's directory (the directory of
//! `plan.json`, which is also the study's output directory): each run's
//! files in its `out_dir`, its result in `results/run-<I>.json`, the
//! report (report.md, summary.json, figures) at the top.
//!
//! In parts: this file the plan itself (its runs, the study, the 1-D
//! reference, reading and writing `plan.json`); `results` one run of a plan
//! and the result files; `collect` the study's report from the results;
//! `error` why a plan was refused.

use std::path::Path;

use physics::Case;
use serde::{Deserialize, Serialize};

use crate::error::HarnessError;
use crate::measure::{Reference, RunResult};
use crate::run::{Progress, Run};
use crate::schedule::run_all;

mod collect;
mod error;
mod results;

pub use collect::{collect, collect_file, Outcome};
pub use error::PlanError;
use error::{checked_case, read, write};
pub use results::{load_results, plan_dir, result_path, run_index};

/// Format version of plan and result files; a file of another version is
/// refused (a different program may plan or run differently).
pub const FORMAT: u32 = 2;

/// Version of the program that writes plan and result files.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Directory of the result files, inside the plan's directory.
pub const RESULTS_DIR: &str = "results";

/// How to make the 1-D reference every run is measured against
/// ([`Reference::new`]); each process solves it again (deterministic, and
/// seconds against the minutes of an SPH run).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReferenceSpec {
    /// Case of the reference.
    pub case: Case,
    /// Start scale of the spin-up.
    pub start_scale: f64,
    /// The spin-up runs at least this long (s).
    pub t_min: f64,
}

impl ReferenceSpec {
    /// Solve the reference.
    pub fn solve(&self) -> Result<Reference, HarnessError> {
        Reference::new(&self.case, self.start_scale, self.t_min)
    }
}

/// Which study, with what its report needs besides the runs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Study {
    /// [`verify::verify`](crate::studies::verify::verify).
    Verify {
        /// The case as run (`--quick` applied).
        case: Case,
        /// `--quick`.
        quick: bool,
        /// Start scale.
        start_scale: f64,
    },
    /// [`converge::converge`](crate::studies::converge::converge): runs scheme by scheme, spacings in the given order.
    Converge {
        /// The case.
        case: Case,
        /// Particle spacings (m).
        spacings: Vec<f64>,
        /// Scheme labels.
        schemes: Vec<String>,
        /// Start scale.
        start_scale: f64,
    },
    /// [`sweep::sweep`](crate::studies::sweep::sweep): one closure per row, an SPH run per closure with `sph`.
    Sweep {
        /// The case.
        case: Case,
        /// (label, case) of each closure.
        closures: Vec<(String, Case)>,
        /// SPH runs too.
        sph: bool,
        /// Start scale.
        start_scale: f64,
    },
}

impl Study {
    /// The study's command name.
    pub fn name(&self) -> &'static str {
        match self {
            Study::Verify { .. } => "verify",
            Study::Converge { .. } => "converge",
            Study::Sweep { .. } => "sweep",
        }
    }

    fn cases(&self) -> Vec<&Case> {
        match self {
            Study::Verify { case, .. } | Study::Converge { case, .. } => vec![case],
            Study::Sweep { case, closures, .. } => std::iter::once(case)
                .chain(closures.iter().map(|c| &c.1))
                .collect(),
        }
    }
}

/// A study split into independent runs (module docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyPlan {
    /// [`FORMAT`].
    pub format: u32,
    /// [`VERSION`] of the program that wrote the plan.
    pub roughbed_version: String,
    /// The study and what its report needs.
    pub study: Study,
    /// The 1-D reference.
    pub reference: ReferenceSpec,
    /// The runs, in plan order (the order of the report); their
    /// directories relative to the plan's directory.
    pub runs: Vec<Run>,
    /// Execution order of the runs in one process: the slowest first, so
    /// that the workers finish together.
    pub order: Vec<usize>,
}

/// FNV-1a hash of a plan file's text, stored in its results so that
/// [`load_results`] refuses results of another plan in the same directory.
pub fn plan_hash(text: &str) -> String {
    format!("{:016x}", physics::numeric::fnv1a(text.as_bytes()))
}

impl StudyPlan {
    /// A plan of the current [`FORMAT`] and [`VERSION`].
    pub fn new(
        study: Study,
        reference: ReferenceSpec,
        runs: Vec<Run>,
        order: Vec<usize>,
    ) -> StudyPlan {
        StudyPlan {
            format: FORMAT,
            roughbed_version: VERSION.to_string(),
            study,
            reference,
            runs,
            order,
        }
    }

    /// The runs with their directories under `dir` ([`Run::in_dir`]).
    pub fn runs_in(&self, dir: &Path) -> Vec<Run> {
        self.runs.iter().map(|r| r.in_dir(dir)).collect()
    }

    /// Every run of the plan on this machine, side by side on a pool of
    /// `threads` ([`run_all`]), results in plan order.
    pub fn run_here(
        &self,
        reference: &Reference,
        dir: &Path,
        threads: Option<usize>,
        progress: &mut Progress,
    ) -> Result<Vec<RunResult>, HarnessError> {
        run_all(
            &self.runs_in(dir),
            &self.order,
            reference,
            threads,
            progress,
        )
    }

    /// The plan as JSON; refuses (an error, not a file that reads back
    /// differently) a plan whose cases do not round-trip.
    pub fn to_json(&self) -> Result<String, PlanError> {
        let text = serde_json::to_string_pretty(self).expect("a plan always serialises");
        let back = StudyPlan::from_json(&text, Path::new("the plan being written"))?;
        let same = back.study.cases() == self.study.cases()
            && back.reference.case == self.reference.case
            && back
                .runs
                .iter()
                .map(|r| &r.case)
                .eq(self.runs.iter().map(|r| &r.case))
            && serde_json::to_string_pretty(&back).ok().as_deref() == Some(text.as_str());
        if !same {
            return Err(PlanError::Case {
                path: "the plan being written".into(),
                what: "plan".into(),
                message: "does not read back unchanged from its JSON".into(),
            });
        }
        Ok(text)
    }

    /// Parse and check a plan (`path` names it in messages): its format
    /// and version, every case valid, the order a permutation of the runs.
    pub fn from_json(text: &str, path: &Path) -> Result<StudyPlan, PlanError> {
        let p = path.display().to_string();
        let parse = |message: String| PlanError::Parse {
            path: p.clone(),
            what: "plan",
            message,
        };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| parse(e.to_string()))?;
        let found = value.get("format").and_then(|f| f.as_u64());
        let found_version = value.get("roughbed_version").and_then(|v| v.as_str());
        match (found, found_version) {
            (Some(f), Some(v)) if f == u64::from(FORMAT) && v == VERSION => {}
            (Some(f), Some(v)) => {
                return Err(PlanError::Version {
                    path: p,
                    found: u32::try_from(f).unwrap_or(u32::MAX),
                    found_version: v.to_string(),
                })
            }
            _ => return Err(parse("no `format` and `roughbed_version`".into())),
        }
        let plan: StudyPlan = serde_json::from_value(value).map_err(|e| parse(e.to_string()))?;
        for (i, c) in plan.study.cases().into_iter().enumerate() {
            checked_case(path, &format!("case {i} of the study"), c)?;
        }
        checked_case(path, "reference case", &plan.reference.case)?;
        for (i, r) in plan.runs.iter().enumerate() {
            checked_case(path, &format!("case of run {i}"), &r.case)?;
            r.case.check_sph().map_err(|e| PlanError::Case {
                path: p.clone(),
                what: format!("case of run {i}"),
                message: e.to_string(),
            })?;
        }
        let mut seen = plan.order.clone();
        seen.sort_unstable();
        if seen != (0..plan.runs.len()).collect::<Vec<_>>() {
            return Err(parse("`order` is not a permutation of the runs".into()));
        }
        Ok(plan)
    }

    /// Read a plan file; returns the plan and the hash of its text ([`plan_hash`]).
    pub fn load(path: &Path) -> Result<(StudyPlan, String), PlanError> {
        let text = read(path)?;
        Ok((StudyPlan::from_json(&text, path)?, plan_hash(&text)))
    }
}

#[cfg(test)]
mod tests;
