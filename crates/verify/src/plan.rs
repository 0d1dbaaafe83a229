//! Study plans (docs/usage.md §3.2): every study is plan → runs → collect.
//! The plan ([`StudyPlan`]) holds the independent SPH runs, each with its
//! fully resolved case, label, start scale, averaging window and output
//! directory, and everything [`collect`] needs to make the study's report.
//! In one process the runs go through [`crate::schedule::run_plans`]; for a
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

use std::path::{Path, PathBuf};

use physics::Case;
use serde::{Deserialize, Serialize};

use crate::error::HarnessError;
use crate::measure::{Reference, RunMetrics, RunResult};
use crate::schedule::{cross_check, run_plans, Progress, RunPlan};
use crate::studies::{converge, sweep, verify};

/// Format version of plan and result files; a file of another version is
/// refused (a different program may plan or run differently).
pub const FORMAT: u32 = 1;

/// Version of the program that writes plan and result files.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Directory of the result files, inside the plan's directory.
pub const RESULTS_DIR: &str = "results";

/// One independent SPH run of a plan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlannedRun {
    /// Label ("mixing length (default scheme)", "default d_p=0.004", ...).
    pub label: String,
    /// The fully resolved case of this run (scheme and closure overrides applied).
    pub case: Case,
    /// Start: `start_scale` × the 1-D profile of the reference case.
    pub start_scale: f64,
    /// Averaging starts here (s).
    pub average_from: f64,
    /// End time (s).
    pub t_end: f64,
    /// Directory of the run's files, relative to the plan's directory
    /// (None = no files besides the result).
    pub out_dir: Option<String>,
}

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
    /// [`verify::verify`].
    Verify {
        /// The case as run (`--quick` applied).
        case: Case,
        /// `--quick`.
        quick: bool,
        /// Start scale.
        start_scale: f64,
    },
    /// [`converge::converge`]: runs scheme by scheme, spacings in the given order.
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
    /// [`sweep::sweep`]: one closure per row, an SPH run per closure with `sph`.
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
    /// The runs, in plan order (the order of the report).
    pub runs: Vec<PlannedRun>,
    /// Execution order of the runs in one process: the slowest first, so
    /// that the workers finish together.
    pub order: Vec<usize>,
}

/// Why a plan, a run of it or its collection was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A plan or result file could not be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// File.
        path: String,
        /// OS message.
        message: String,
    },
    /// Not a plan or result file of this program.
    #[error("{path}: not a roughbed {what} file: {message}")]
    Parse {
        /// File.
        path: String,
        /// "plan" or "result".
        what: &'static str,
        /// Parser message.
        message: String,
    },
    /// Written by a program of another format or version.
    #[error(
        "{path}: written by roughbed {found_version} (file format {found}); this is roughbed \
         {VERSION} (format {FORMAT}): write the plan again with `roughbed plan` of this program"
    )]
    Version {
        /// File.
        path: String,
        /// Format found.
        found: u32,
        /// Program version found.
        found_version: String,
    },
    /// A case in the plan is not valid or does not round-trip.
    #[error("{path}: {what}: {message}")]
    Case {
        /// File.
        path: String,
        /// Which case.
        what: String,
        /// Why.
        message: String,
    },
    /// `--index` outside the plan.
    #[error("--index {index}: out of range: the plan has {runs} run(s), allowed 0 <= --index <= {last}", last = .runs.saturating_sub(1))]
    Index {
        /// Index asked for.
        index: usize,
        /// Runs in the plan.
        runs: usize,
    },
    /// The plan has no runs (`roughbed sweep` without `--sph`).
    #[error("the plan has no runs: nothing to run (collect it directly)")]
    NoRuns,
    /// Results missing when collecting.
    #[error(
        "{dir}: no result of run(s) {list} of {runs} (run `roughbed run-plan PLAN --index I` for each)",
        list = .missing.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
    )]
    Missing {
        /// The results directory.
        dir: String,
        /// Missing run indices.
        missing: Vec<usize>,
        /// Runs in the plan.
        runs: usize,
    },
    /// A result file that does not belong to this plan.
    #[error("{path}: {message}")]
    Result {
        /// File.
        path: String,
        /// Why.
        message: String,
    },
    /// The study itself failed (a run blew up, a figure could not be drawn, ...).
    #[error(transparent)]
    Harness(#[from] HarnessError),
}

impl PlanError {
    /// Bad input (a file, an index or a plan directory given by the user),
    /// as opposed to a failing run or output.
    pub fn is_input(&self) -> bool {
        !matches!(self, PlanError::Harness(_))
    }
}

fn read(path: &Path) -> Result<String, PlanError> {
    std::fs::read_to_string(path).map_err(|e| PlanError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn write(path: &Path, text: &str) -> Result<(), PlanError> {
    crate::error::write(path, text).map_err(PlanError::from)
}

/// A case read from a plan: valid, and the same case the plan was written
/// with (serialised JSON → case → its TOML → validated case, equal).
fn checked_case(path: &Path, what: &str, case: &Case) -> Result<(), PlanError> {
    let err = |message: String| PlanError::Case {
        path: path.display().to_string(),
        what: what.to_string(),
        message,
    };
    let again = Case::from_toml(&case.to_toml(), what, &[]).map_err(|e| err(e.to_string()))?;
    if &again != case {
        return Err(err("does not survive validation unchanged".into()));
    }
    Ok(())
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
        runs: Vec<PlannedRun>,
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

    /// The runs as [`RunPlan`]s, their directories under `dir`.
    pub fn run_plans(&self, dir: &Path, threads: Option<usize>) -> Vec<RunPlan> {
        self.runs
            .iter()
            .map(|r| RunPlan {
                label: r.label.clone(),
                case: r.case.clone(),
                start_scale: r.start_scale,
                average_from: r.average_from,
                t_end: r.t_end,
                threads,
                out_dir: r.out_dir.as_ref().map(|d| dir.join(d)),
            })
            .collect()
    }

    /// Every run of the plan on this machine, side by side on a pool of
    /// `threads` ([`run_plans`]), results in plan order.
    pub fn run_here(
        &self,
        reference: &Reference,
        dir: &Path,
        threads: Option<usize>,
        progress: &mut Progress,
    ) -> Result<Vec<RunResult>, HarnessError> {
        run_plans(
            &self.run_plans(dir, threads),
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

    /// Write the plan atomically (temp file + rename).
    pub fn save(&self, path: &Path) -> Result<(), PlanError> {
        write(path, &self.to_json()?)
    }

    /// Read a plan file; returns the plan and the hash of its text ([`plan_hash`]).
    pub fn load(path: &Path) -> Result<(StudyPlan, String), PlanError> {
        let text = read(path)?;
        Ok((StudyPlan::from_json(&text, path)?, plan_hash(&text)))
    }
}

/// The directory of a plan file: where its runs and results go.
pub fn plan_dir(plan_file: &Path) -> PathBuf {
    match plan_file.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Result file of run `index` in the plan's directory `dir`.
pub fn result_path(dir: &Path, index: usize) -> PathBuf {
    dir.join(RESULTS_DIR).join(format!("run-{index}.json"))
}

/// The result file of one run.
#[derive(Debug, Serialize, Deserialize)]
struct RunRecord {
    format: u32,
    roughbed_version: String,
    /// [`plan_hash`] of the plan file the run was made from.
    plan_hash: String,
    index: usize,
    label: String,
    case: Case,
    start_scale: f64,
    average_from: f64,
    metrics: RunMetrics,
    output: sph::RunOutput,
}

impl RunRecord {
    fn into_result(self) -> RunResult {
        RunResult {
            label: self.label,
            case: self.case,
            start_scale: self.start_scale,
            average_from: self.average_from,
            output: self.output,
            metrics: self.metrics,
        }
    }
}

/// Run `index` of `plan` (its directory `dir`, `hash` the [`plan_hash`] of
/// the plan file): the run's files in its directory and its result in
/// [`result_path`], both written atomically. Refuses an index outside the
/// plan before any work.
pub fn run_index(
    plan: &StudyPlan,
    hash: &str,
    dir: &Path,
    index: usize,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<RunResult, PlanError> {
    if plan.runs.is_empty() {
        return Err(PlanError::NoRuns);
    }
    if index >= plan.runs.len() {
        return Err(PlanError::Index {
            index,
            runs: plan.runs.len(),
        });
    }
    let reference = plan.reference.solve()?;
    let run = &plan.run_plans(dir, threads)[index];
    let result = cross_check(run, &reference, progress)?;
    let record = RunRecord {
        format: FORMAT,
        roughbed_version: VERSION.to_string(),
        plan_hash: hash.to_string(),
        index,
        label: result.label.clone(),
        case: result.case.clone(),
        start_scale: result.start_scale,
        average_from: result.average_from,
        metrics: result.metrics.clone(),
        output: result.output.clone(),
    };
    let text = serde_json::to_string(&record).expect("a result always serialises");
    // the result must read back as it is: NaN is stored as null, an
    // infinite value would come back as NaN and is refused here
    let back: RunRecord = serde_json::from_str(&text).map_err(|e| PlanError::Result {
        path: result_path(dir, index).display().to_string(),
        message: format!("does not read back: {e}"),
    })?;
    let same = back.case == record.case
        && format!("{:?}", (&back.metrics, &back.output))
            == format!("{:?}", (&record.metrics, &record.output));
    if !same {
        return Err(PlanError::Result {
            path: result_path(dir, index).display().to_string(),
            message: "the run's output does not read back unchanged from JSON (an infinite value?)"
                .into(),
        });
    }
    write(&result_path(dir, index), &text)?;
    Ok(result)
}

/// The results of every run of `plan` from `dir` ([`run_index`]), in plan
/// order; names every missing run, refuses a result of another plan.
pub fn load_results(plan: &StudyPlan, hash: &str, dir: &Path) -> Result<Vec<RunResult>, PlanError> {
    let missing: Vec<usize> = (0..plan.runs.len())
        .filter(|&i| !result_path(dir, i).is_file())
        .collect();
    if !missing.is_empty() {
        return Err(PlanError::Missing {
            dir: dir.join(RESULTS_DIR).display().to_string(),
            missing,
            runs: plan.runs.len(),
        });
    }
    let mut out = Vec::with_capacity(plan.runs.len());
    for (i, planned) in plan.runs.iter().enumerate() {
        let path = result_path(dir, i);
        let p = path.display().to_string();
        let text = read(&path)?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| PlanError::Parse {
                path: p.clone(),
                what: "result",
                message: e.to_string(),
            })?;
        let found = value.get("format").and_then(|f| f.as_u64());
        let found_version = value.get("roughbed_version").and_then(|v| v.as_str());
        if found != Some(u64::from(FORMAT)) || found_version != Some(VERSION) {
            return Err(PlanError::Version {
                path: p,
                found: found.map_or(0, |f| u32::try_from(f).unwrap_or(u32::MAX)),
                found_version: found_version.unwrap_or("unknown").to_string(),
            });
        }
        let record: RunRecord = serde_json::from_value(value).map_err(|e| PlanError::Parse {
            path: p.clone(),
            what: "result",
            message: e.to_string(),
        })?;
        if record.plan_hash != hash || record.index != i || record.label != planned.label {
            return Err(PlanError::Result {
                path: p,
                message: format!(
                    "was written for another plan (or another run): run it again with \
                     `roughbed run-plan PLAN --index {i}`"
                ),
            });
        }
        out.push(record.into_result());
    }
    Ok(out)
}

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
        } => Outcome::Verify(Box::new(verify::collect(
            case,
            *quick,
            *start_scale,
            dir,
            reference,
            runs,
            wall_seconds,
        )?)),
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

/// Collect a plan file whose runs went separately ([`run_index`]): load
/// the plan and every result, solve the reference, make the report in the
/// plan's directory.
pub fn collect_file(plan_file: &Path) -> Result<Outcome, PlanError> {
    let (plan, hash) = StudyPlan::load(plan_file)?;
    let dir = plan_dir(plan_file);
    let runs = load_results(&plan, &hash, &dir)?;
    let reference = plan.reference.solve()?;
    Ok(collect(&plan, &dir, &reference, &runs, None)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plan reads back as written (cases equal, the same JSON), a plan of
    /// another format is refused naming it, and an index outside the plan
    /// is refused before any work (docs/usage.md §3.2).
    #[test]
    fn plan_round_trips_and_refuses_other_formats_and_indices() {
        let opts = verify::VerifyOptions {
            quick: false,
            start_scale: 1.0,
            out_dir: PathBuf::new(),
            threads: None,
            paper: true,
            sps: false,
        };
        let (plan, _) =
            verify::plan(&Case::bundled("laminar", &[]).unwrap().unwrap(), &opts).unwrap();
        let text = plan.to_json().unwrap();
        let back = StudyPlan::from_json(&text, Path::new("p.json")).unwrap();
        assert_eq!(back.runs.len(), 2);
        assert_eq!(back.runs[1].case, plan.runs[1].case);
        assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);

        let other = text.replacen("\"format\": 1", "\"format\": 7", 1);
        let e = StudyPlan::from_json(&other, Path::new("p.json")).unwrap_err();
        assert!(matches!(e, PlanError::Version { found: 7, .. }), "{e}");
        assert!(e.to_string().contains("format 7"), "{e}");
        let e = StudyPlan::from_json("[1, 2]", Path::new("p.json")).unwrap_err();
        assert!(matches!(e, PlanError::Parse { .. }), "{e}");

        let e = run_index(&plan, "h", Path::new("unused"), 2, None, &mut |_, _| {}).unwrap_err();
        assert!(matches!(e, PlanError::Index { index: 2, runs: 2 }), "{e}");
        assert!(e.to_string().contains("allowed 0 <= --index <= 1"), "{e}");
        assert!(e.is_input());
    }

    /// A result record with NaN (an empty bin, an undefined metric) and
    /// numbers that need all 17 digits reads back bit for bit; an
    /// infinite value would not, and is what `run_index` refuses.
    #[test]
    fn a_result_with_nan_reads_back_bit_exactly() {
        let x = 0.1 + 0.2; // 0.30000000000000004
        let profile = sph::BinProfile {
            z: vec![x, 1.0 / 3.0],
            u: vec![f64::NAN, -2.5e-300],
            ..Default::default()
        };
        let plane_flux = sph::PlaneFlux {
            nu_numerical: vec![f64::NAN, x],
            ..Default::default()
        };
        let output = sph::RunOutput {
            profile,
            plane_flux,
            windows: vec![sph::WindowProfile {
                t0: 0.0,
                t1: x,
                u: vec![f64::NAN],
                u_mean: f64::NAN,
            }],
            history: vec![sph::HistoryRow {
                t: x,
                q: f64::NAN,
                kinetic_energy: 1e-17,
                u_max: 0.0,
                density_spread: 5e-324,
                dt: 1.0 / 7.0,
                z_mean: -0.0,
            }],
            trend: f64::NAN,
            steady: false,
            q_mean: x,
            stats: sph::RunStats {
                steps: 1,
                total_steps: 1,
                wall_seconds: x,
                fluid_particles: 2,
                wall_particles: 3,
                particle_steps_per_second: f64::NAN,
                dt_limit: sph::DtLimit::Cfl,
                dt: x,
                t: x,
            },
            interrupted: false,
        };
        let metrics: RunMetrics = serde_json::from_str(
            r#"{"e_u": 0.30000000000000004, "e_u_column": null, "max_deviation": 0.25,
                "max_deviation_z": null, "surface_deviation": -0.5, "surface_deviation_z": 1.0,
                "bins_column": 4, "e_u_transient": null, "e_u_closure": null, "e_tau_total": 1e-5,
                "e_tau_bins": 0.0, "e_tau_model": null, "pressure_share_mid": 0.5,
                "pressure_stress_mid": null, "nu_numerical_mid": null, "nu_t_mid": 1.0,
                "model_stress_mid": 2.0, "q_ratio": 1.0, "trend": null, "steady": true,
                "steadiness_judged": false, "bins": 3}"#,
        )
        .unwrap();
        assert!(metrics.e_u_transient.is_nan() && metrics.e_u_closure.is_nan());
        let record = RunRecord {
            format: FORMAT,
            roughbed_version: VERSION.into(),
            plan_hash: "h".into(),
            index: 0,
            label: "l".into(),
            case: Case::bundled("laminar", &[]).unwrap().unwrap(),
            start_scale: 1.0,
            average_from: x,
            metrics,
            output,
        };
        let text = serde_json::to_string(&record).unwrap();
        let back: RunRecord = serde_json::from_str(&text).unwrap();
        assert_eq!(
            format!("{:?}", (&back.metrics, &back.output)),
            format!("{:?}", (&record.metrics, &record.output))
        );
        assert_eq!(back.output.history[0].t.to_bits(), x.to_bits());
        assert_eq!(back.output.profile.u[1].to_bits(), (-2.5e-300f64).to_bits());
        assert_eq!(back.case, record.case);
        // an infinite value comes back as NaN: not exact, refused by run_index
        let mut inf = record;
        inf.output.q_mean = f64::INFINITY;
        let text = serde_json::to_string(&inf).unwrap();
        let back: RunRecord = serde_json::from_str(&text).unwrap();
        assert!(back.output.q_mean.is_nan());
    }
}
