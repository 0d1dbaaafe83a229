//! One module per subcommand; shared argument handling in this file.

pub mod calibrate;
pub mod cases;
pub mod collect;
pub mod column;
pub mod completions;
pub mod converge;
pub mod external;
pub mod plan;
pub mod progress;
pub mod rating;
pub mod run_plan;
pub mod sph;
pub mod spinup;
pub mod sweep;
pub mod verify;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use physics::Case;

/// How much to print.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verbosity {
    Quiet,
    Normal,
    Verbose,
}

impl Verbosity {
    pub fn from_flags(quiet: bool, verbose: bool) -> Verbosity {
        if quiet {
            Verbosity::Quiet
        } else if verbose {
            Verbosity::Verbose
        } else {
            Verbosity::Normal
        }
    }

    /// Progress bars only on a terminal and when not quiet.
    pub fn progress_bars(self) -> bool {
        self != Verbosity::Quiet && std::io::stderr().is_terminal()
    }
}

/// `--quiet` was given: the case's plausibility warnings are not printed
/// (set once by `main`, read by [`CaseArgs::load`]).
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Record the verbosity for what is printed while a case is loaded.
pub fn set_verbosity(v: Verbosity) {
    QUIET.store(v == Verbosity::Quiet, std::sync::atomic::Ordering::Relaxed);
}

/// The signal that stopped a study (SIGINT or SIGTERM); 0 while none came.
static SIGNAL: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

/// The harness's stop flag ([`::verify::run::stop_flag`]), for the
/// signal handler.
static STOP: std::sync::OnceLock<&'static std::sync::atomic::AtomicBool> =
    std::sync::OnceLock::new();

#[cfg(unix)]
extern "C" fn on_signal(sig: libc::c_int) {
    use std::sync::atomic::Ordering;
    if SIGNAL.swap(sig, Ordering::SeqCst) != 0 {
        // the second signal: stop at once
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(128 + sig) };
    }
    if let Some(f) = STOP.get() {
        f.store(true, Ordering::SeqCst);
    }
}

/// SIGINT and SIGTERM stop the SPH runs of a study (`verify`, `converge`,
/// `sweep --sph`, `run-plan`) cleanly: each run writes its checkpoint and
/// stops, runs not yet started do not start; a second signal ends the
/// process at once. [`exit_if_stopped`] then ends the command.
pub fn stop_studies_on_signals() {
    let flag: &'static std::sync::Arc<std::sync::atomic::AtomicBool> =
        Box::leak(Box::new(::verify::run::stop_flag()));
    let _ = STOP.set(flag);
    #[cfg(unix)]
    // SAFETY: installing a handler that only stores to atomics (and calls
    // the async-signal-safe _exit) before the study's threads start.
    unsafe {
        let h = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
        libc::signal(libc::SIGINT, h);
        libc::signal(libc::SIGTERM, h);
    }
}

/// A study's plan and 1-D reference, after the warnings about the case's
/// SPH settings ([`warn_sph_settings`] with the reference's steady state).
pub fn warned(
    case: &Case,
    planned: (::verify::plan::StudyPlan, ::verify::measure::Reference),
    v: Verbosity,
) -> (::verify::plan::StudyPlan, ::verify::measure::Reference) {
    warn_sph_settings(case, Some(&planned.1.steady), v);
    planned
}

/// A planned study in this process with progress bars: its runs side by
/// side on `threads` (`StudyPlan::run_and_collect`, the report's wall time
/// from `started`), stopped cleanly by SIGINT/SIGTERM
/// ([`stop_studies_on_signals`], [`exit_if_stopped`]).
pub fn run_study(
    plan: &::verify::plan::StudyPlan,
    reference: &::verify::measure::Reference,
    dir: &Path,
    threads: Option<usize>,
    started: std::time::Instant,
    v: Verbosity,
) -> anyhow::Result<::verify::plan::Outcome> {
    let mut bars = progress::SphBars::new(v);
    stop_studies_on_signals();
    let outcome = plan.run_and_collect(reference, dir, threads, started, &mut |l, p| {
        bars.update(l, p)
    });
    bars.finish();
    exit_if_stopped(dir);
    Ok(outcome?)
}

/// After a study: when a signal stopped it, say where the checkpoints are
/// and which command continues the study (the same command: its runs
/// resume from their checkpoints), and exit 128 + the signal (130 for
/// SIGINT, 143 for SIGTERM).
pub fn exit_if_stopped(dir: &Path) {
    let sig = SIGNAL.load(std::sync::atomic::Ordering::SeqCst);
    if sig == 0 {
        return;
    }
    let name = match sig {
        2 => "SIGINT",
        15 => "SIGTERM",
        _ => "a signal",
    };
    let mut cmd = String::from("roughbed");
    for a in std::env::args().skip(1) {
        cmd.push(' ');
        cmd.push_str(&sph::shell_word(&a));
    }
    eprintln!(
        "interrupted by {name}: each unfinished run wrote its checkpoint into its directory \
         under {}; continue the study (its unfinished runs resume from their checkpoints) \
         with:\n  {cmd}",
        dir.display()
    );
    std::process::exit(128 + sig);
}

/// Bad user input (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// Numerical failure (exit code 3).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct NumericalError(pub String);

/// A verification tolerance failed (exit code 4).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ToleranceFailed(pub String);

/// The message of an error and its causes, joined by ": " (as anyhow's
/// `{:#}`), leaving out a cause whose text the message so far already ends
/// with: an error that keeps its `std::io::Error` as its source also prints
/// it in its own text ("cannot write PATH: OS MESSAGE").
pub fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if text.is_empty() {
            text = c;
        } else if !text.ends_with(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// Map an error chain to the documented exit code.
pub fn exit_code(e: &anyhow::Error) -> i32 {
    for cause in e.chain() {
        if cause.is::<physics::CaseError>() || cause.is::<InputError>() {
            return 2;
        }
        // a plan file, index or plan directory that cannot be used is bad
        // input; a failing run goes on down the chain
        if cause
            .downcast_ref::<::verify::plan::PlanError>()
            .is_some_and(|p| p.is_input())
        {
            return 2;
        }
        // a refused checkpoint or bad run options are bad input, a failed
        // write is I/O; only a blow-up is a numerical failure
        match cause.downcast_ref::<::sph::SphError>() {
            Some(::sph::SphError::Checkpoint { .. } | ::sph::SphError::Options(_)) => return 2,
            Some(::sph::SphError::Io { .. }) => return 1,
            _ => {}
        }
        if cause.is::<NumericalError>()
            || cause.is::<::column::ColumnError>()
            || cause.is::<::sph::SphError>()
        {
            return 3;
        }
        if cause.is::<ToleranceFailed>() {
            return 4;
        }
    }
    1
}

/// Case selection shared by every subcommand.
#[derive(Debug, Clone, clap::Args)]
pub struct CaseArgs {
    /// Case file (TOML, keys in docs/physics.md and cases/kazemi2017.toml) or
    /// the name of a bundled case; default: the embedded paper case (kazemi2017).
    #[arg(value_name = "CASE")]
    pub case: Option<PathBuf>,
    /// Override a case key, e.g. `--set sph.particle_spacing=0.004` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

impl CaseArgs {
    /// Load, override and validate the case.
    pub fn load(&self) -> anyhow::Result<Case> {
        let sets: Vec<&str> = self.set.iter().map(String::as_str).collect();
        let case = match &self.case {
            // A bundled case name (`roughbed column laminar`) when no such file exists.
            Some(p) if !p.exists() && bundled(p).is_some() => {
                let name = bundled(p).expect("checked");
                Case::bundled(name, &sets).expect("a bundled case")?
            }
            Some(p) if !p.exists() => return Err(missing_case(p).into()),
            Some(p) => Case::from_file(p, &sets)?,
            None => Case::from_toml(physics::PAPER_CASE_TOML, "embedded paper case", &sets)?,
        };
        // values the bounds accept but no river or flume has: likely a
        // unit slip (docs/physics.md §3.2)
        if !QUIET.load(std::sync::atomic::Ordering::Relaxed) {
            for w in case.plausibility_warnings() {
                eprintln!("warning: {w}");
            }
        }
        Ok(case)
    }

    /// The case file this command reads, if CASE names a file (not a
    /// bundled case or the embedded paper case): an input no output may
    /// replace ([`refuse_overwriting_inputs`]).
    pub fn input_file(&self) -> Option<&Path> {
        self.case.as_deref().filter(|p| p.exists())
    }

    /// As [`CaseArgs::load`], plus the SPH-only consistency checks.
    pub fn load_for_sph(&self) -> anyhow::Result<Case> {
        let case = self.load()?;
        case.check_sph()?;
        Ok(case)
    }
}

/// A CASE that is neither a file nor a bundled case: bad input, with the
/// nearest bundled case name when there is one close to it.
fn missing_case(p: &Path) -> InputError {
    let stem = p
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let hint = match physics::nearest_bundled_case(&stem) {
        Some(n) => format!("; did you mean the bundled case `{n}`?"),
        None => {
            let names: Vec<&str> = physics::BUNDLED_CASES.iter().map(|(n, _)| *n).collect();
            format!("; the bundled cases are {}", names.join(", "))
        }
    };
    InputError(format!(
        "cannot read case file {}: no such file, and not the name of a bundled case{hint} \
         (`roughbed cases` lists them)",
        p.display()
    ))
}

/// The name of the bundled case that `p` names (a bare name, no directory
/// or extension).
fn bundled(p: &Path) -> Option<&'static str> {
    physics::bundled_case(p.to_str()?).map(|(name, _)| name)
}

/// Output directory: `--out DIR` or `out/<command>-<case>`, created if missing.
pub fn out_dir(out: Option<&Path>, command: &str, case: &Case) -> anyhow::Result<PathBuf> {
    let dir = match out {
        Some(d) => d.to_path_buf(),
        None => PathBuf::from("out").join(format!("{command}-{}", case.name)),
    };
    if let Ok(m) = std::fs::metadata(&dir) {
        if !m.is_dir() {
            return Err(InputError(format!(
                "--out {}: exists and is not a directory ({}); give a directory",
                dir.display(),
                kind_of(&m)
            ))
            .into());
        }
    }
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create output directory {}", dir.display()))?;
    Ok(dir)
}

/// What a file system entry is, for messages.
fn kind_of(m: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = m.file_type();
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if m.is_dir() {
        "a directory"
    } else if m.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

/// Whether `a` and `b` name the same existing file: the same device and
/// inode on Unix (so a symbolic or hard link to an input counts as that
/// input), the same canonical path elsewhere.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

/// Refuse (bad input, before anything is written) when one of the files a
/// command is about to write, `outputs`, is one of its inputs (`(what,
/// path)`: the case file, a gaugings file): a command never writes over
/// what it reads (docs/usage.md §4).
pub fn refuse_overwriting_inputs(
    outputs: &[PathBuf],
    inputs: &[(&str, &Path)],
) -> anyhow::Result<()> {
    for out in outputs {
        for (what, input) in inputs {
            if same_file(out, input) {
                return Err(InputError(format!(
                    "{}: is {what} of this command ({}); refusing to write over an input \
                     (give another output path)",
                    out.display(),
                    input.display()
                ))
                .into());
            }
        }
    }
    Ok(())
}

/// Write a file atomically, with the path in the error. A symbolic link is
/// written through (its target is replaced, the link stays); an existing
/// target that is not a regular file (device, directory, FIFO, socket) is
/// refused as bad input, never replaced (docs/usage.md §4).
pub fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    if let Ok(m) = std::fs::metadata(path) {
        if !m.is_file() {
            return Err(InputError(format!(
                "{}: is {}, not a regular file; refusing to replace it (give the path of a file)",
                path.display(),
                kind_of(&m)
            ))
            .into());
        }
    }
    physics::io::atomic_write(path, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Exit 4 (a tolerance failed) with one `FAIL:` line per reason on stderr;
/// `what` ends the error line ("verification check(s) failed").
pub fn fail_on(reasons: &[String], what: &str) -> anyhow::Result<()> {
    if reasons.is_empty() {
        return Ok(());
    }
    for r in reasons {
        eprintln!("FAIL: {r}");
    }
    Err(ToleranceFailed(format!("{} {what}", reasons.len())).into())
}

/// `--threads N`: at least one worker (omit the option for all cores).
pub fn check_threads(threads: Option<usize>) -> anyhow::Result<()> {
    if threads == Some(0) {
        return Err(InputError(
            "--threads 0: out of range: allowed --threads >= 1 (omit --threads to use all cores)"
                .into(),
        )
        .into());
    }
    Ok(())
}

/// `--start-scale S` of the SPH studies: 0 <= S <= 3 (× the 1-D profile).
pub fn check_start_scale(s: f64) -> anyhow::Result<()> {
    if !(s.is_finite() && (0.0..=3.0).contains(&s)) {
        return Err(InputError(format!(
            "--start-scale {s}: out of range: allowed 0 <= --start-scale <= 3 (x the steady 1-D profile)"
        ))
        .into());
    }
    Ok(())
}

/// Relaxation time of the steady flow (s), [`::column::relaxation_time`].
pub fn relaxation_time(case: &Case, s: &::column::Summary) -> f64 {
    ::column::relaxation_time(case, s)
}

/// Warnings for a 1-D result outside the model's regime (docs/usage.md
/// §1.2): a laminar closure at a turbulent Reynolds number, a supercritical
/// flow. (Whether the case's SPH sound speed suits the velocity is an SPH
/// matter, warned by [`warn_sph_settings`] before an SPH run.)
pub fn regime_warnings(case: &Case, s: &::column::Summary) -> Vec<String> {
    let mut w = Vec::new();
    if case.turbulence.model == physics::TurbulenceModel::Laminar && s.reynolds > 2000.0 {
        w.push(format!(
            "turbulence.model = \"laminar\" at Reynolds number U h / nu = {:.3e} > 2000: a flow \
             this fast is turbulent, so the laminar result (U = {:.4} m/s) is not physical; use \
             turbulence.model = \"mixing-length\"",
            s.reynolds, s.u_mean
        ));
    }
    if s.froude > 1.0 {
        w.push(format!(
            "Froude number {:.3} > 1: supercritical flow (U = {:.4} m/s); check the bed inputs \
             (bed.drag_coefficient, bed.roughness_height, turbulence.zero_reference) if the \
             reach is not known to be supercritical",
            s.froude, s.u_mean
        ));
    }
    w
}

/// Print `warnings` on stderr unless quiet.
pub fn print_warnings(warnings: &[String], v: Verbosity) {
    if v != Verbosity::Quiet {
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
}

/// Weak compressibility needs c0 >= 10 × the largest expected velocity
/// (density errors ~ Ma² <= 1 %). The 1-D steady maximum velocity of the
/// case (`steady`, the solution the run starts from or is measured
/// against; none when the 1-D solve failed) is the expected one; warn (not
/// refuse: a spin-up from rest never gets there quickly) when c0 is below
/// 10 × it.
pub fn warn_sph_settings(case: &Case, steady: Option<&::column::Steady>, v: Verbosity) {
    if v == Verbosity::Quiet {
        return;
    }
    if case.sph.kernel == physics::KernelKind::Cubic
        && case.sph.kernel_correction == physics::KernelCorrection::Pressure
    {
        eprintln!(
            "warning: sph.kernel_correction = \"pressure\" with sph.kernel = \"cubic\": with \
             ~21 neighbours the corrected gradient is ill-conditioned and a still layer does \
             not stay still (docs/validation.md §4); use sph.kernel = \"wendland\" with \
             sph.smoothing_ratio = 2, or --set sph.kernel_correction=off"
        );
    }
    if let Some(s) = steady {
        let u = s.summary.u_max;
        if case.sph.sound_speed < 10.0 * u {
            eprintln!(
                "warning: sph.sound_speed = {} m/s is below 10 x the expected maximum velocity \
                 {u:.3} m/s of the 1-D model (Mach {:.2}); density errors grow like Ma^2 — \
                 consider --set sph.sound_speed={:.1}",
                case.sph.sound_speed,
                u / case.sph.sound_speed,
                (10.0 * u).ceil()
            );
        }
    }
}
