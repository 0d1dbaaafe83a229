//! Schemes and sizes: the scheme presets of the studies ([`PAPER_SCHEME`],
//! [`Scheme`]) and the `--quick` size of a case ([`quick_case`]).

use physics::Case;

use crate::error::HarnessError;

/// Overrides that select the paper's plain SPH formulation: cubic spline,
/// h = 1.3 d_p, symmetric pressure gradient, no shifting (docs/sph.md, docs/validation.md §2).
pub const PAPER_SCHEME: &[&str] = &[
    "sph.kernel=cubic",
    "sph.smoothing_ratio=1.3",
    "sph.pressure_gradient=paper",
    "sph.shifting=0",
    "sph.kernel_correction=off",
];

/// Overrides that select the paper's numerics in full: its plain SPH
/// formulation ([`PAPER_SCHEME`]) with its speed of sound c0 = 16 m/s,
/// Monaghan's predictor–corrector and the Courant number 0.2
/// (docs/validation.md §6).
pub const PAPER_C16_SCHEME: &[&str] = &[
    "sph.kernel=cubic",
    "sph.smoothing_ratio=1.3",
    "sph.pressure_gradient=paper",
    "sph.shifting=0",
    "sph.kernel_correction=off",
    "sph.sound_speed=16",
    "sph.integrator=predictor-corrector",
    "sph.cfl=0.2",
];

/// Particle spacing of `--quick` runs (m).
pub const QUICK_SPACING: f64 = 0.004;

/// Averaging window of `--quick` runs (s).
pub const QUICK_WINDOW: f64 = 4.0;

/// The CI-sized version of a case: d_p = 4 mm and a 4 s averaging window
/// (the window still starts after the 1-D relaxation time,
/// [`crate::run::Window::after_relaxation`]),
/// gated by the case's `[verify.quick]`, the gates measured at that size
/// (docs/validation.md §1, [`crate::targets`]).
pub fn quick_case(case: &Case) -> Result<Case, HarnessError> {
    let window = (case.sph.t_end - case.sph.average_from).min(QUICK_WINDOW);
    Ok(case
        .with_overrides(&[
            &format!("sph.particle_spacing={QUICK_SPACING}"),
            &format!("sph.t_end={}", case.sph.average_from + window),
        ])?
        .with_quick_gates())
}

/// A scheme for [`crate::studies::converge`]: label and case overrides.
#[derive(Debug, Clone)]
pub struct Scheme {
    /// Label.
    pub label: String,
    /// Overrides applied to the case.
    pub overrides: Vec<String>,
}

impl Scheme {
    /// The case's own (default) scheme.
    pub fn default_scheme() -> Scheme {
        Scheme {
            label: "default".into(),
            overrides: Vec::new(),
        }
    }
    /// The paper's plain scheme.
    pub fn paper() -> Scheme {
        Scheme {
            label: "paper".into(),
            overrides: PAPER_SCHEME.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// The paper's plain scheme with its c0 = 16 m/s and the
    /// predictor–corrector ([`PAPER_C16_SCHEME`]).
    pub fn paper_c16() -> Scheme {
        Scheme {
            label: "paper-c16".into(),
            overrides: PAPER_C16_SCHEME.iter().map(|s| s.to_string()).collect(),
        }
    }
    /// The default scheme with the paper's c0 = 16 m/s, the
    /// predictor–corrector and the Courant number 0.2 (the alternative
    /// numerics of docs/validation.md §7).
    pub fn default_c16() -> Scheme {
        Scheme {
            label: "default-c16".into(),
            overrides: vec![
                "sph.sound_speed=16".into(),
                "sph.integrator=predictor-corrector".into(),
                "sph.cfl=0.2".into(),
            ],
        }
    }
}
