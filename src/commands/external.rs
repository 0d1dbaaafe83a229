//! `roughbed verify --external PATH`: another code's snapshots verified
//! against the case (docs/usage.md §3.3).

use std::path::PathBuf;

use external::{ExternalError, ExternalOptions, Fluid, Format, Units};

use super::{out_dir, InputError, Verbosity};

/// The snapshot format of `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FormatArg {
    /// From the path: a .pvd, a directory's files, the file's extension.
    Auto,
    /// VTK XML .vtp/.vtu (with a .pvd for the times) or legacy .vtk.
    Vtk,
    /// CSV with a header row.
    Csv,
    /// SPHysics2D PART_nnnn files.
    Sphysics2d,
    /// PySPH .npz/.hdf5 output.
    Pysph,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Auto => Format::Auto,
            FormatArg::Vtk => Format::Vtk,
            FormatArg::Csv => Format::Csv,
            FormatArg::Sphysics2d => Format::Sphysics2d,
            FormatArg::Pysph => Format::Pysph,
        }
    }
}

/// The length unit of `--units`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum UnitsArg {
    /// Metres, m/s.
    M,
    /// Millimetres, mm/s.
    Mm,
}

/// The options of the external path of `roughbed verify`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExternalArgs {
    /// Verify another code's particle snapshots instead of running roughbed's SPH: a .pvd
    /// collection, a directory of snapshots, or one file (docs/usage.md §3.3)
    #[arg(long, value_name = "PATH")]
    pub external: Option<PathBuf>,
    /// Snapshot format (with --external)
    #[arg(long, value_enum, default_value_t = FormatArg::Auto, requires = "external")]
    pub format: FormatArg,
    /// Start of the time averaging in the snapshots' time (s); default the case's
    /// sph.average_from (with --external)
    #[arg(
        long,
        value_name = "T",
        requires = "external",
        allow_negative_numbers = true
    )]
    pub average_from: Option<f64>,
    /// Which particles are fluid: auto (the kind labelled fluid), all, or a kind label such as
    /// a PySPH array name or a type value (with --external)
    #[arg(
        long,
        value_name = "KIND",
        default_value = "auto",
        requires = "external"
    )]
    pub fluid: String,
    /// Length unit of the snapshots: m (and m/s) or mm (and mm/s) (with --external)
    #[arg(long, value_enum, default_value_t = UnitsArg::M, requires = "external")]
    pub units: UnitsArg,
}

/// Run the external verification and report like `roughbed verify`.
pub fn run(
    path: PathBuf,
    args: &ExternalArgs,
    study: &super::verify::Study,
    out: Option<&std::path::Path>,
    v: Verbosity,
) -> anyhow::Result<()> {
    if let Some(s) = study.start_scale {
        super::check_start_scale(s)?;
    }
    if study.no_paper || study.no_sps {
        return Err(InputError(
            "--no-paper/--no-sps: not with --external (the external run is the only run)".into(),
        )
        .into());
    }
    let mut case = study.case.load()?;
    if study.quick {
        case = ::verify::schemes::quick_case(&case)?;
    }
    let dir = out_dir(out, "verify-external", &case)?;
    let opts = ExternalOptions {
        path,
        format: args.format.into(),
        average_from: args.average_from,
        fluid: args.fluid.parse::<Fluid>().expect("infallible"),
        units: match args.units {
            UnitsArg::M => Units::Metres,
            UnitsArg::Mm => Units::Millimetres,
        },
        start_scale: study.start_scale,
        out_dir: dir.clone(),
    };
    let outcome = match external::verify_external(&case, &opts) {
        Ok(o) => o,
        Err(e) if e.is_input() => return Err(InputError(e.to_string()).into()),
        Err(ExternalError::Harness(h)) => return Err(h.into()),
        Err(e) => return Err(e.into()),
    };
    super::print_warnings(&outcome.warnings, v);
    super::verify::print_report(&outcome.report, &dir, v)
}
