//! One run of a plan in its own process ([`run_index`]) and its result file,
//! and reading the results of every run back ([`load_results`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{read, write, PlanError, StudyPlan, FORMAT, RESULTS_DIR, VERSION};

use crate::measure::RunResult;
use crate::run::{Options, Progress};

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

/// The result file of one run: which plan and run it is of, and the result.
#[derive(Debug, Serialize, Deserialize)]
pub(super) struct RunRecord {
    pub(super) format: u32,
    pub(super) roughbed_version: String,
    /// [`plan_hash`](super::plan_hash) of the plan file the run was made from.
    pub(super) plan_hash: String,
    pub(super) index: usize,
    pub(super) result: RunResult,
}

/// Run `index` of `plan` (its directory `dir`, `hash` the [`plan_hash`](super::plan_hash) of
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
    let opts = Options {
        threads,
        ..Default::default()
    };
    let result = plan.runs[index]
        .in_dir(dir)
        .cross_check(&reference, &opts, progress)?;
    let record = RunRecord {
        format: FORMAT,
        roughbed_version: VERSION.to_string(),
        plan_hash: hash.to_string(),
        index,
        result,
    };
    let text = serde_json::to_string(&record).expect("a result always serialises");
    // the result must read back as it is: NaN is stored as null, an
    // infinite value would come back as NaN and is refused here
    let back: RunRecord = serde_json::from_str(&text).map_err(|e| PlanError::Result {
        path: result_path(dir, index).display().to_string(),
        message: format!("does not read back: {e}"),
    })?;
    let (a, b) = (&back.result, &record.result);
    let same = a.case == b.case
        && format!("{:?}", (&a.metrics, &a.output)) == format!("{:?}", (&b.metrics, &b.output));
    if !same {
        return Err(PlanError::Result {
            path: result_path(dir, index).display().to_string(),
            message: "the run's output does not read back unchanged from JSON (an infinite value?)"
                .into(),
        });
    }
    write(&result_path(dir, index), &text)?;
    Ok(record.result)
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
        if record.plan_hash != hash || record.index != i || record.result.label != planned.label {
            return Err(PlanError::Result {
                path: p,
                message: format!(
                    "was written for another plan (or another run): run it again with \
                     `roughbed run-plan PLAN --index {i}`"
                ),
            });
        }
        out.push(record.result);
    }
    Ok(out)
}
