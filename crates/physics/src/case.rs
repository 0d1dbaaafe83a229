//! Case definition: parsing, `--set` overrides and validation.
//!
//! A case file (`cases/*.toml`; every key with its unit in cases/kazemi2017.toml) may give any subset of the keys of
//! the embedded paper case [`PAPER_CASE_TOML`]; the others take the paper
//! values. Unknown keys are errors (with the nearest valid key suggested),
//! every value is type- and range-checked, and consistency between keys is
//! checked (drag zone inside the water column, `z_m` below `H`, at least ten
//! particles over the depth, ...). Every error names where the value came
//! from (file and line, or `--set`), the key, the value and the allowed range.
//!
//! ```
//! let case = physics::Case::paper();
//! assert_eq!(case.flow.depth, 0.05);
//! let deeper = case.with_overrides(&["flow.depth=0.1"]).unwrap();
//! assert_eq!(deeper.flow.depth, 0.1);
//! let err = case.with_overrides(&["flow.depth=-1"]).unwrap_err();
//! assert!(err.to_string().contains("flow.depth"));
//! ```

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

/// The paper case (Kazemi et al., Table 2), compiled into the binary.
pub const PAPER_CASE_TOML: &str = include_str!("../../../cases/kazemi2017.toml");

/// The bundled cases (`cases/*.toml`) by name, compiled into the binary; the
/// first is the default.
pub const BUNDLED_CASES: &[(&str, &str)] = &[
    ("kazemi2017", PAPER_CASE_TOML),
    ("laminar", include_str!("../../../cases/laminar.toml")),
    (
        "gravel-reach",
        include_str!("../../../cases/gravel-reach.toml"),
    ),
];

/// The bundled case called `name`: its name and TOML text, if there is one.
pub fn bundled_case(name: &str) -> Option<(&'static str, &'static str)> {
    BUNDLED_CASES.iter().find(|(n, _)| *n == name).copied()
}

/// Error in a case definition. The message names location, key, value and
/// the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CaseError {
    /// The case file could not be read.
    #[error("cannot read case file {path}: {message}")]
    Io { path: String, message: String },
    /// The text is not valid TOML.
    #[error("{origin}: not valid TOML: {message}")]
    Syntax { origin: String, message: String },
    /// A key that the case format does not have.
    #[error("{origin}: unknown key `{key}`{hint}")]
    UnknownKey {
        origin: String,
        key: String,
        hint: String,
    },
    /// A case file that sets no key at all (a mistake, not "the paper case").
    #[error(
        "{origin}: the case file sets no keys; a case file gives at least the keys that \
         differ from the paper case (run without a CASE argument for the paper case itself, \
         or start from `roughbed cases kazemi2017 > my-case.toml`)"
    )]
    Empty { origin: String },
    /// A `--set` argument that is not `KEY=VALUE`.
    #[error("--set `{text}`: expected KEY=VALUE, e.g. --set sph.particle_spacing=0.004")]
    BadOverride { text: String },
    /// A value of the wrong type, out of range or inconsistent with another key.
    #[error("{origin}: `{key}` = {value}: {allowed}")]
    Invalid {
        origin: String,
        key: String,
        value: String,
        allowed: String,
    },
}

/// Turbulence closure (`turbulence.model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurbulenceModel {
    /// Nezu–Rodi mixing length `l_m = κ (z − z_m) sqrt(1 − z/H)`.
    MixingLength,
    /// SPS-Smagorinsky, `ν_t = (C_s Δ)² |S|`.
    Sps,
    /// No turbulence model: viscosity only.
    Laminar,
    /// Standard k-ε (Launder–Spalding constants), docs/physics.md §2.1;
    /// in SPH per-particle transport (docs/sph.md §9).
    KEpsilon,
}

/// SPH kernel (`sph.kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// Cubic B-spline, 2-D normalisation 10/(7π h²), support 2h.
    Cubic,
    /// Wendland C2, 2-D normalisation 7/(4π h²), support 2h.
    Wendland,
}

/// Wall treatment of the bed (`sph.wall`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallKind {
    /// Generalised wall boundary of Adami, Hu & Adams (2012).
    Adami,
    /// Dynamic boundary particles (SPHysics / DualSPHysics DBC).
    Dbc,
}

/// Pressure-gradient scheme (`sph.pressure_gradient`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PressureGradient {
    /// Symmetric form of paper eq 9: −Σ m_b (P_a/ρ_a² + P_b/ρ_b²) ∇_a W_ab.
    Paper,
    /// Difference form −Σ m_b (P_b − P_a)/(ρ_a ρ_b) ∇_a W_ab (blind to a uniform pressure).
    Difference,
    /// Symmetric form on the dynamic pressure P − ρ0 g (H − z), with the
    /// buoyancy remainder g (ρ0/ρ − 1) replacing vertical gravity.
    HydrostaticSplit,
}

/// Kernel gradient correction (`sph.kernel_correction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelCorrection {
    /// Plain kernel gradients.
    Off,
    /// Bonet–Lok renormalised gradient ½(L_a + L_b)∇W in the pressure term only.
    Pressure,
}

/// Time integrator of the SPH model (`sph.integrator`), docs/sph.md §4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Monaghan's predictor–corrector (two force evaluations per step).
    PredictorCorrector,
    /// Symplectic Euler, density first: ρ, then u with the new pressure,
    /// then x with the new velocity (one force evaluation per step).
    Symplectic,
    /// As `Symplectic`, but the positions move with the mean of the old and
    /// the new velocity, x^{n+1} = x^n + dt ½(u^n + u^{n+1}) (one force
    /// evaluation per step; docs/sph.md §4).
    MeanDrift,
}

/// Initial state of an SPH run (`sph.init`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Init {
    /// At rest.
    Rest,
    /// `init_scale` × the steady 1-D column profile of the same case.
    Column,
}

/// The spelling of a choice value in a case file: its serde name, the one
/// definition of it (error messages, reports and the CLI use this).
pub fn value_name<T: Serialize>(v: &T) -> String {
    match Value::try_from(v) {
        Ok(Value::String(s)) => s,
        other => panic!("a choice value serialises to a string, got {other:?}"),
    }
}

/// `ALL` (every value, in the order error messages list them) and `name()`
/// ([`value_name`]) for a choice enum.
macro_rules! choice_values {
    ($t:ident, [$($v:ident),+ $(,)?]) => {
        impl $t {
            /// Every value, in the order error messages list them.
            pub const ALL: &'static [$t] = &[$($t::$v),+];
            /// The spelling in a case file ([`value_name`]).
            pub fn name(self) -> String {
                value_name(&self)
            }
        }
        // does not compile when a variant is missing from the list
        const _: fn($t) = |v| match v {
            $($t::$v => ()),+
        };
    };
}

choice_values!(TurbulenceModel, [MixingLength, Sps, Laminar, KEpsilon]);
choice_values!(KernelKind, [Cubic, Wendland]);
choice_values!(WallKind, [Adami, Dbc]);
choice_values!(PressureGradient, [Paper, Difference, HydrostaticSplit]);
choice_values!(Init, [Rest, Column]);
choice_values!(KernelCorrection, [Off, Pressure]);
choice_values!(Integrator, [Symplectic, MeanDrift, PredictorCorrector]);

/// `[flow]`: the water column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flow {
    /// H (m): free-surface level above the datum z = 0.
    pub depth: f64,
    /// S0 (-): bed slope.
    pub slope: f64,
    /// ν0 (m²/s): kinematic viscosity.
    pub viscosity: f64,
    /// ρ0 (kg/m³): reference density.
    pub density: f64,
    /// g (m/s²): gravitational acceleration.
    pub gravity: f64,
}

/// `[bed]`: the rough bed and its drag zone.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bed {
    /// z_b (m): bed level (no-slip wall of the models).
    pub level: f64,
    /// d_s (m): grain diameter.
    pub grain_diameter: f64,
    /// C_d (-): drag coefficient of the grains (0 switches drag off).
    pub drag_coefficient: f64,
    /// R_k (m): drag-zone thickness above z_b.
    pub roughness_height: f64,
}

impl Bed {
    /// z_b + R_k (m): top of the drag zone (exclusive), docs/physics.md §1.
    /// The one definition: [`Case::drag_top`] and [`crate::Drag::top`] are this.
    pub fn drag_top(&self) -> f64 {
        self.level + self.roughness_height
    }
}

/// `[turbulence]`: the closure and its constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Turbulence {
    /// Closure used by both models.
    pub model: TurbulenceModel,
    /// κ (-): von Kármán constant.
    pub kappa: f64,
    /// z_m (m): zero reference of the mixing length.
    pub zero_reference: f64,
    /// C_s (-): Smagorinsky constant.
    pub smagorinsky: f64,
    /// C_I (-): isotropic SPS constant.
    pub ci: f64,
}

/// `[column]`: numerics of the 1-D model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnSettings {
    /// Number of finite-volume cells over z_b..H (-).
    pub cells: usize,
    /// Grid clustering strength towards the bed and the drag-zone edge (-); 0 = uniform.
    pub stretching: f64,
    /// Newton stopping tolerance on the scaled residual norm (-).
    pub tolerance: f64,
}

/// `[sph]`: numerics of the SPH model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphSettings {
    /// d_p (m): particle spacing.
    pub particle_spacing: f64,
    /// Kernel function.
    pub kernel: KernelKind,
    /// h / d_p (-).
    pub smoothing_ratio: f64,
    /// c0 (m/s): numerical speed of sound.
    pub sound_speed: f64,
    /// L (m): periodic domain length.
    pub length: f64,
    /// Wall treatment.
    pub wall: WallKind,
    /// δ of δ-SPH density diffusion (-); 0 = off.
    pub density_diffusion: f64,
    /// Pressure-gradient scheme.
    pub pressure_gradient: PressureGradient,
    /// Particle-shifting coefficient (-); 0 = off.
    pub shifting: f64,
    /// β (-): fraction of the hydrostatic pressure ρ0 g (H − z) removed by
    /// `pressure_gradient = "hydrostatic-split"` (1 = the full split).
    pub split_fraction: f64,
    /// Kernel gradient correction of the pressure term.
    pub kernel_correction: KernelCorrection,
    /// Courant number (-).
    pub cfl: f64,
    /// Time integrator.
    pub integrator: Integrator,
    /// Initial state.
    pub init: Init,
    /// Scale of the 1-D profile for `init = "column"` (-).
    pub init_scale: f64,
    /// (s) physical end time.
    pub t_end: f64,
    /// (s) time at which averaging starts.
    pub average_from: f64,
    /// (s) sampling interval of the averages.
    pub sample_every: f64,
    /// (s) physical time between checkpoints.
    pub checkpoint_every: f64,
}

/// `[verify]`: tolerances of the cross-check harness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifySettings {
    /// Max relative L2 velocity error E_u (-).
    pub e_u: f64,
    /// Max relative L2 error of the plane-flux total stress E_τ (-).
    pub e_tau: f64,
    /// Max relative discharge trend over the averaging window (-).
    pub steadiness: f64,
    /// Max relative L2 velocity error over the whole water column
    /// 0 < z < H (-), docs/validation.md §1.
    pub e_u_column: f64,
    /// Max pointwise |u_sph − u_1d| / u_1d over the bins of the whole
    /// column (-), docs/validation.md §1.
    pub max_deviation: f64,
    /// Max E_u of a run whose closure is not the reference's, against the
    /// 1-D transient of its own closure (-), docs/validation.md §6d.
    pub e_u_closure: f64,
}

/// A complete, validated case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Case {
    /// Short name (used for output directories).
    pub name: String,
    /// One-line description.
    pub description: String,
    pub flow: Flow,
    pub bed: Bed,
    pub turbulence: Turbulence,
    pub column: ColumnSettings,
    pub sph: SphSettings,
    pub verify: VerifySettings,
    /// Where each key's value came from (`file:line`, `--set ...`), for the
    /// messages of checks made after parsing ([`Case::check_sph`]). Not part
    /// of the case's value: ignored by `==`, not serialised.
    #[serde(skip)]
    pub origins: KeyOrigins,
}

/// Where each key's value came from, for error messages.
type Origins = BTreeMap<String, String>;

/// [`Origins`] that compare equal whatever they hold (a case's value does
/// not depend on where it was written).
#[derive(Debug, Clone, Default)]
pub struct KeyOrigins(Origins);

impl PartialEq for KeyOrigins {
    fn eq(&self, _: &KeyOrigins) -> bool {
        true
    }
}

impl KeyOrigins {
    /// Whether `key` was derived from `bed.grain_diameter`
    /// ([`derive_bed_from_grain`]) rather than given.
    pub fn is_derived(&self, key: &str) -> bool {
        self.0.get(key).is_some_and(|o| o.starts_with(DERIVED))
    }

    /// Origin of `key`, or "default (paper case)" for a key the case file did
    /// not set.
    pub fn of(&self, key: &str) -> String {
        origin_of(&self.0, key)
    }
}

/// Origin prefix of a key derived from the grain size.
const DERIVED: &str = "derived from bed.grain_diameter";

/// The keys [`derive_bed_from_grain`] can fill in.
pub const GRAIN_DERIVED_KEYS: [&str; 3] = [
    "bed.roughness_height",
    "bed.level",
    "turbulence.zero_reference",
];

/// Bed geometry from the grain size (docs/physics.md §3.1): when the case
/// file or a `--set` gives `bed.grain_diameter` = d_s but not some of the
/// keys below, those take the packed-sphere geometry of the paper case
/// (Table 2 and Fig 3 of Kazemi et al., d_s = 24 mm), scaled with d_s:
///
/// * `bed.roughness_height` R_k = d_s/2 (paper §2: the interfacial sub-layer
///   is half a grain);
/// * `bed.level` z_b = −d_s/3 (bed d_s/2 below the crests, datum z = 0 d_s/6
///   below the crests: paper z_b = −8 mm with the datum 4 mm below the crests);
/// * `turbulence.zero_reference` z_m = z_b + 0.1875 d_s (paper: 4.5 mm above
///   the bed level for 24 mm spheres), from the resolved z_b.
///
/// Explicit keys win. A non-numeric or non-positive d_s derives nothing (the
/// validation then names it).
fn derive_bed_from_grain(merged: &mut Table, origins: &mut Origins) {
    if !origins.contains_key("bed.grain_diameter") {
        return;
    }
    let ds = match merged["bed"].get("grain_diameter") {
        Some(Value::Float(f)) => *f,
        Some(Value::Integer(i)) => *i as f64,
        _ => return,
    };
    if !(ds.is_finite() && ds > 0.0) {
        return;
    }
    let origin = format!(
        "{DERIVED} = {ds} m (packed-sphere geometry of the paper case, docs/physics.md §3.1)"
    );
    fn set(merged: &mut Table, origins: &mut Origins, full: &str, v: f64, origin: &str) {
        if origins.contains_key(full) {
            return;
        }
        let (section, key) = full.split_once('.').expect("section.key");
        merged[section]
            .as_table_mut()
            .expect("sections are tables (checked on merge)")
            .insert(key.into(), Value::Float(tidy(v)));
        origins.insert(full.into(), origin.into());
    }
    set(merged, origins, "bed.roughness_height", 0.5 * ds, &origin);
    set(merged, origins, "bed.level", -ds / 3.0, &origin);
    let zb = match merged["bed"].get("level") {
        Some(Value::Float(f)) => *f,
        Some(Value::Integer(i)) => *i as f64,
        _ => return,
    };
    set(
        merged,
        origins,
        "turbulence.zero_reference",
        zb + 0.1875 * ds,
        &origin,
    );
}

/// `x` rounded to 9 significant digits, so that messages print 0.2009, not
/// 0.20090000000000002.
fn tidy(x: f64) -> f64 {
    format!("{x:.8e}").parse().unwrap_or(x)
}

fn origin_of(origins: &Origins, key: &str) -> String {
    origins
        .get(key)
        .cloned()
        .unwrap_or_else(|| "default (paper case)".into())
}

impl Case {
    /// The embedded paper case.
    pub fn paper() -> Case {
        Case::from_toml(PAPER_CASE_TOML, "embedded paper case", &[])
            .expect("the embedded paper case is valid")
    }

    /// Read a case file and apply `--set` overrides (`KEY=VALUE`).
    pub fn from_file(path: &Path, overrides: &[&str]) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|e| CaseError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Case::parse(&text, &path.display().to_string(), overrides, Some(path))
    }

    /// Parse a case from TOML text (`origin` names it in messages), with
    /// `--set` overrides applied on top.
    pub fn from_toml(text: &str, origin: &str, overrides: &[&str]) -> Result<Case, CaseError> {
        Case::parse(text, origin, overrides, None)
    }

    /// [`Case::from_toml`]; for a user's case file (`file`) an empty file is
    /// refused and a missing `name` / `description` is derived from the file
    /// name instead of taking the paper case's (docs/usage.md §1.1).
    fn parse(
        text: &str,
        origin: &str,
        overrides: &[&str],
        file: Option<&Path>,
    ) -> Result<Case, CaseError> {
        let base: Table = PAPER_CASE_TOML
            .parse()
            .expect("the embedded paper case is valid TOML");
        let mut user: Table = text
            .parse()
            .map_err(|e: toml::de::Error| CaseError::Syntax {
                origin: syntax_origin(origin, text, &e),
                message: e.message().to_string(),
            })?;
        // keys a case file leaves out that are filled in from the file itself
        let mut from_file: Vec<&str> = Vec::new();
        if let Some(path) = file {
            if user.is_empty() {
                return Err(CaseError::Empty {
                    origin: origin.to_string(),
                });
            }
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let name: String = stem
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            if !user.contains_key("name") && !name.is_empty() {
                user.insert("name".into(), Value::String(name));
                from_file.push("name");
            }
            if !user.contains_key("description") {
                from_file.push("description");
                user.insert(
                    "description".into(),
                    Value::String(format!(
                        "case file {origin} (keys not given take the paper-case values)"
                    )),
                );
            }
        }
        let mut merged = base.clone();
        let mut origins = Origins::new();
        let lines = KeyLines::of(text);
        merge(&base, &mut merged, &user, "", &mut origins, &|key| {
            format!("{origin}:{}", lines.line(key))
        })?;
        for k in from_file {
            origins.insert(k.into(), format!("from the file name {origin}"));
        }
        for o in overrides {
            apply_override(&base, &mut merged, o, &mut origins)?;
        }
        derive_bed_from_grain(&mut merged, &mut origins);
        Case::from_table(&merged, &origins)
    }

    /// This case with `KEY=VALUE` overrides applied, re-validated.
    pub fn with_overrides(&self, overrides: &[&str]) -> Result<Case, CaseError> {
        let text = self.to_toml();
        let mut case = Case::from_toml(&text, &format!("case `{}`", self.name), overrides)?;
        // keys not overridden keep where they came from
        for (k, v) in &self.origins.0 {
            if !case
                .origins
                .0
                .get(k)
                .is_some_and(|o| o.starts_with("--set"))
            {
                case.origins.0.insert(k.clone(), v.clone());
            }
        }
        Ok(case)
    }

    /// The resolved case as TOML (every key).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a case always serialises")
    }

    /// The resolved case as TOML ([`Case::to_toml`]) with where each key's
    /// value came from as a comment at the end of its line: the file and
    /// line, `--set`, derived from the grain size, or the paper-case
    /// default. Still a valid case file.
    pub fn to_toml_with_origins(&self) -> String {
        let mut out = String::new();
        let mut section = String::new();
        let mut in_multiline = false;
        for line in self.to_toml().lines() {
            let t = line.trim();
            out.push_str(line);
            if in_multiline {
                // inside a multi-line string: nothing to annotate until it closes
                in_multiline = !(t.contains("\"\"\"") || t.contains("'''"));
            } else if t.starts_with('[') && t.ends_with(']') {
                section = t[1..t.len() - 1].to_string();
            } else if let Some((k, v)) = t.split_once(" = ") {
                let v = v.trim();
                let opens = |q: &str| v.starts_with(q) && !(v.len() >= 6 && v.ends_with(q));
                if opens("\"\"\"") || opens("'''") {
                    in_multiline = true;
                } else {
                    let key = if section.is_empty() {
                        k.to_string()
                    } else {
                        format!("{section}.{k}")
                    };
                    out.push_str(&format!("  # {}", self.origins.of(&key)));
                }
            }
            out.push('\n');
        }
        out
    }

    /// A stable 64-bit FNV-1a hash of the resolved case (for checkpoints).
    pub fn hash(&self) -> u64 {
        crate::numeric::fnv1a(self.to_toml().as_bytes())
    }

    /// H' = H − z_b (m): water-column height above the bed.
    pub fn column_height(&self) -> f64 {
        self.flow.depth - self.bed.level
    }

    /// u* = sqrt(g S0 (H − z_b)) (m/s): shear velocity at the bed.
    pub fn shear_velocity(&self) -> f64 {
        (self.flow.gravity * self.flow.slope * self.column_height()).sqrt()
    }

    /// Linear shear law of steady uniform flow, τ(z) = ρ g S0 (H − z) (Pa).
    pub fn linear_shear_stress(&self, z: f64) -> f64 {
        self.flow.density * self.flow.gravity * self.flow.slope * (self.flow.depth - z)
    }

    /// h = smoothing_ratio · d_p (m): SPH smoothing length.
    pub fn smoothing_length(&self) -> f64 {
        self.sph.smoothing_ratio * self.sph.particle_spacing
    }

    /// 2h (m): radius of the SPH kernel support (both kernels vanish beyond
    /// it, docs/sph.md §2).
    pub fn support(&self) -> f64 {
        2.0 * self.smoothing_length()
    }

    /// z_b + R_k (m): top of the drag zone (exclusive), [`Bed::drag_top`].
    pub fn drag_top(&self) -> f64 {
        self.bed.drag_top()
    }

    /// H − 2h (m): bottom of the surface band, the layer within one kernel
    /// support of the free surface where the SPH kernel is truncated. The
    /// SPH-vs-1-D comparisons (E_u, E_τ, the mid-depth band) use only
    /// z < H − 2h (docs/validation.md §1).
    pub fn surface_band(&self) -> f64 {
        self.flow.depth - self.support()
    }

    /// One line naming the SPH scheme (kernel, pressure term, correction,
    /// shifting, δ-SPH, wall), for reports.
    pub fn scheme_summary(&self) -> String {
        let s = &self.sph;
        let kernel = match s.kernel {
            KernelKind::Cubic => "cubic spline",
            KernelKind::Wendland => "Wendland C2",
        };
        let pressure = match s.pressure_gradient {
            PressureGradient::Paper => "symmetric pressure term".to_string(),
            PressureGradient::Difference => "difference pressure term".to_string(),
            PressureGradient::HydrostaticSplit => format!(
                "symmetric pressure term on P − β ρ0 g (H − z), β = {}",
                s.split_fraction
            ),
        };
        let correction = match s.kernel_correction {
            KernelCorrection::Off => "",
            KernelCorrection::Pressure => " with Bonet–Lok kernel-gradient correction",
        };
        let wall = match s.wall {
            WallKind::Adami => "Adami",
            WallKind::Dbc => "DBC",
        };
        let integrator = match s.integrator {
            Integrator::Symplectic => "symplectic",
            Integrator::MeanDrift => "one-evaluation step with mean-velocity drift",
            Integrator::PredictorCorrector => "predictor–corrector",
        };
        format!(
            "{kernel}, h = {} d_p, {pressure}{correction}, shifting {}, δ-SPH {}, {wall} walls, \
             c0 = {} m/s, {integrator}",
            s.smoothing_ratio, s.shifting, s.density_diffusion, s.sound_speed
        )
    }

    /// Wall-particle layers needed to cover the kernel support 2h (at least 3).
    pub fn wall_layers(&self) -> usize {
        ((2.0 * self.sph.smoothing_ratio - 1e-9).ceil() as usize).max(3)
    }

    /// Consistency checks that only matter to the SPH model (the column
    /// model runs cases that fail them): at least 10 particles over the
    /// column, a domain length that is a whole number (>= 4) of spacings and
    /// at least twice the kernel support.
    pub fn check_sph(&self) -> Result<(), CaseError> {
        let sph = &self.sph;
        let height = self.column_height();
        let invalid = |key: &str, value: f64, allowed: String| CaseError::Invalid {
            origin: self.origins.of(key),
            key: key.into(),
            value: value.to_string(),
            allowed,
        };
        if height / sph.particle_spacing < 10.0 - 1e-9 {
            return Err(invalid(
                "sph.particle_spacing",
                sph.particle_spacing,
                format!(
                    "out of range: at least 10 particles over flow.depth - bed.level = {} m \
                     are needed, i.e. sph.particle_spacing <= {} m",
                    tidy(height),
                    tidy(height / 10.0)
                ),
            ));
        }
        let cells_in_length = sph.length / sph.particle_spacing;
        if (cells_in_length - cells_in_length.round()).abs() > 1e-6 * cells_in_length
            || cells_in_length.round() < 4.0
        {
            return Err(invalid(
                "sph.length",
                sph.length,
                format!(
                    "must be a whole number (>= 4) of sph.particle_spacing = {} m; \
                     nearest allowed: {} m",
                    sph.particle_spacing,
                    tidy(cells_in_length.round().max(4.0) * sph.particle_spacing)
                ),
            ));
        }
        let support = self.support();
        if sph.length < 2.0 * support {
            return Err(invalid(
                "sph.length",
                sph.length,
                format!(
                    "must be at least twice the kernel support 2h = {} m, \
                     i.e. >= {} m",
                    tidy(support),
                    tidy(2.0 * support)
                ),
            ));
        }
        Ok(())
    }

    fn from_table(t: &Table, origins: &Origins) -> Result<Case, CaseError> {
        let r = Reader { t, origins };
        use Bound::*;
        let flow = Flow {
            depth: r.num(
                "flow.depth",
                Open(0.0),
                Closed(1e3),
                "m (free-surface level above the datum)",
            )?,
            slope: r.num("flow.slope", Open(0.0), Closed(0.1), "-")?,
            viscosity: r.num("flow.viscosity", Open(0.0), Closed(1.0), "m^2/s")?,
            density: r.num("flow.density", Open(0.0), Closed(1e5), "kg/m^3")?,
            gravity: r.num("flow.gravity", Open(0.0), Closed(100.0), "m/s^2")?,
        };
        let bed = Bed {
            level: r.num("bed.level", Open(-1e3), Open(flow.depth), "m")?,
            grain_diameter: r.num("bed.grain_diameter", Open(0.0), Closed(10.0), "m")?,
            drag_coefficient: r.num("bed.drag_coefficient", Closed(0.0), Closed(100.0), "-")?,
            roughness_height: r.num("bed.roughness_height", Closed(0.0), Closed(1e3), "m")?,
        };
        let height = flow.depth - bed.level;
        if bed.drag_top() >= flow.depth {
            return Err(r.invalid(
                "bed.roughness_height",
                format!(
                    "the drag zone z_b..z_b+R_k must lie inside the water column: \
                     allowed 0 <= R_k < flow.depth - bed.level = {height} m"
                ),
            ));
        }
        let turbulence = Turbulence {
            model: r.choice("turbulence.model")?,
            kappa: r.num("turbulence.kappa", Open(0.0), Closed(1.0), "-")?,
            zero_reference: r.num(
                "turbulence.zero_reference",
                Closed(bed.level),
                Open(flow.depth),
                "m (between bed.level and flow.depth)",
            )?,
            smagorinsky: r.num("turbulence.smagorinsky", Open(0.0), Closed(1.0), "-")?,
            ci: r.num("turbulence.ci", Closed(0.0), Closed(1.0), "-")?,
        };
        // The mixing length vanishes below z_m; with z_m at or above the top
        // of the drag zone only viscosity carries the stress into the zone and
        // the flow above slides on a viscous film (U of 5-100 m/s on the
        // paper and field cases). docs/physics.md §1, docs/usage.md §1.1.
        let top = bed.drag_top();
        let zm = turbulence.zero_reference;
        if turbulence.model == TurbulenceModel::MixingLength
            && (zm >= top && !(bed.roughness_height == 0.0 && zm == bed.level))
        {
            let allowed = if bed.roughness_height > 0.0 {
                format!(
                    "allowed bed.level <= z_m < bed.level + bed.roughness_height, i.e. {} <= z_m < {} m \
                     (the paper case has z_m about 0.3 R_k below the top of the drag zone)",
                    tidy(bed.level),
                    tidy(top)
                )
            } else {
                format!(
                    "with no drag zone (bed.roughness_height = 0) z_m must equal bed.level = {} m",
                    tidy(bed.level)
                )
            };
            return Err(r.invalid(
                "turbulence.zero_reference",
                format!(
                    "at or above the top of the drag zone z_b + R_k = {} m: the mixing length \
                     would vanish down to z_m, only viscosity would carry the shear stress into \
                     the drag zone and the flow would slide on a viscous film (absurd velocities); \
                     {allowed}",
                    tidy(top)
                ),
            ));
        }
        let column = ColumnSettings {
            cells: r.int("column.cells", 10, 1_000_000)?,
            stretching: r.num("column.stretching", Closed(0.0), Closed(10.0), "-")?,
            tolerance: r.num("column.tolerance", Open(0.0), Closed(1e-2), "-")?,
        };
        let sph = SphSettings {
            particle_spacing: r.num("sph.particle_spacing", Open(0.0), Closed(10.0), "m")?,
            kernel: r.choice("sph.kernel")?,
            smoothing_ratio: r.num("sph.smoothing_ratio", Closed(1.0), Closed(3.0), "-")?,
            sound_speed: r.num("sph.sound_speed", Open(0.0), Closed(1e4), "m/s")?,
            length: r.num("sph.length", Open(0.0), Closed(1e3), "m")?,
            wall: r.choice("sph.wall")?,
            density_diffusion: r.num("sph.density_diffusion", Closed(0.0), Closed(1.0), "-")?,
            pressure_gradient: r.choice("sph.pressure_gradient")?,
            shifting: r.num("sph.shifting", Closed(0.0), Closed(10.0), "-")?,
            split_fraction: r.num("sph.split_fraction", Closed(0.0), Closed(1.0), "-")?,
            kernel_correction: r.choice("sph.kernel_correction")?,
            cfl: r.num("sph.cfl", Open(0.0), Closed(1.0), "-")?,
            integrator: r.choice("sph.integrator")?,
            init: r.choice("sph.init")?,
            init_scale: r.num("sph.init_scale", Closed(0.0), Closed(10.0), "-")?,
            t_end: r.num("sph.t_end", Open(0.0), Closed(1e5), "s")?,
            average_from: r.num("sph.average_from", Closed(0.0), Closed(1e5), "s")?,
            sample_every: r.num("sph.sample_every", Open(0.0), Closed(1e3), "s")?,
            checkpoint_every: r.num("sph.checkpoint_every", Open(0.0), Closed(1e5), "s")?,
        };
        if sph.average_from >= sph.t_end {
            return Err(r.invalid(
                "sph.average_from",
                format!("must be below sph.t_end = {} s", sph.t_end),
            ));
        }
        let verify = VerifySettings {
            e_u: r.num("verify.e_u", Open(0.0), Closed(10.0), "-")?,
            e_tau: r.num("verify.e_tau", Open(0.0), Closed(10.0), "-")?,
            steadiness: r.num("verify.steadiness", Open(0.0), Closed(10.0), "-")?,
            e_u_column: r.num("verify.e_u_column", Open(0.0), Closed(10.0), "-")?,
            max_deviation: r.num("verify.max_deviation", Open(0.0), Closed(10.0), "-")?,
            e_u_closure: r.num("verify.e_u_closure", Open(0.0), Closed(10.0), "-")?,
        };
        let name = r.string("name")?;
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_' || c == '.')
        {
            return Err(r.invalid(
                "name",
                "must be non-empty and use only letters, digits, '-', '_' and '.' \
                 (it names output directories)"
                    .into(),
            ));
        }
        Ok(Case {
            name,
            description: r.string("description")?,
            flow,
            bed,
            turbulence,
            column,
            sph,
            verify,
            origins: KeyOrigins(origins.clone()),
        })
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} — {}", self.name, self.description)
    }
}

enum Bound {
    Open(f64),
    Closed(f64),
}

impl Bound {
    fn admits_above(&self, v: f64) -> bool {
        match *self {
            Bound::Open(b) => v > b,
            Bound::Closed(b) => v >= b,
        }
    }
    fn admits_below(&self, v: f64) -> bool {
        match *self {
            Bound::Open(b) => v < b,
            Bound::Closed(b) => v <= b,
        }
    }
}

struct Reader<'a> {
    t: &'a Table,
    origins: &'a Origins,
}

impl Reader<'_> {
    fn get(&self, key: &str) -> &Value {
        let mut cur = self.t;
        let parts: Vec<&str> = key.split('.').collect();
        for p in &parts[..parts.len() - 1] {
            cur = cur[*p]
                .as_table()
                .expect("sections are tables (checked on merge)");
        }
        &cur[parts[parts.len() - 1]]
    }

    fn origin(&self, key: &str) -> String {
        origin_of(self.origins, key)
    }

    fn invalid(&self, key: &str, allowed: String) -> CaseError {
        CaseError::Invalid {
            origin: self.origin(key),
            key: key.into(),
            value: self.get(key).to_string(),
            allowed,
        }
    }

    fn num(&self, key: &str, lo: Bound, hi: Bound, unit: &str) -> Result<f64, CaseError> {
        let v = match self.get(key) {
            Value::Float(f) => *f,
            Value::Integer(i) => *i as f64,
            _ => return Err(self.invalid(key, format!("expected a number ({unit})"))),
        };
        if !v.is_finite() || !lo.admits_above(v) || !hi.admits_below(v) {
            let l = match lo {
                Bound::Open(b) => format!("{b} < "),
                Bound::Closed(b) => format!("{b} <= "),
            };
            let h = match hi {
                Bound::Open(b) => format!(" < {b}"),
                Bound::Closed(b) => format!(" <= {b}"),
            };
            return Err(self.invalid(key, format!("out of range: allowed {l}{key}{h} ({unit})")));
        }
        Ok(v)
    }

    fn int(&self, key: &str, lo: i64, hi: i64) -> Result<usize, CaseError> {
        match self.get(key) {
            Value::Integer(i) if (lo..=hi).contains(i) => Ok(*i as usize),
            Value::Integer(_) => {
                Err(self.invalid(key, format!("out of range: allowed {lo} <= {key} <= {hi}")))
            }
            _ => Err(self.invalid(key, format!("expected a whole number in {lo}..={hi}"))),
        }
    }

    fn string(&self, key: &str) -> Result<String, CaseError> {
        match self.get(key) {
            Value::String(s) => Ok(s.clone()),
            _ => Err(self.invalid(key, "expected a string".into())),
        }
    }

    fn choice<T: for<'de> Deserialize<'de>>(&self, key: &str) -> Result<T, CaseError> {
        let allowed = choices(key);
        let s = match self.get(key) {
            Value::String(s) => s.clone(),
            _ => return Err(self.invalid(key, format!("expected one of {allowed}"))),
        };
        T::deserialize(Value::String(s))
            .map_err(|_| self.invalid(key, format!("expected one of {allowed}")))
    }
}

/// The allowed values of a choice key, as error messages list them.
fn choices(key: &str) -> String {
    match key {
        "turbulence.model" => quoted(TurbulenceModel::ALL),
        "sph.kernel" => quoted(KernelKind::ALL),
        "sph.wall" => quoted(WallKind::ALL),
        "sph.pressure_gradient" => quoted(PressureGradient::ALL),
        "sph.init" => quoted(Init::ALL),
        "sph.kernel_correction" => quoted(KernelCorrection::ALL),
        "sph.integrator" => quoted(Integrator::ALL),
        _ => "the documented values".into(),
    }
}

fn quoted<T: Serialize>(all: &[T]) -> String {
    all.iter()
        .map(|v| format!("\"{}\"", value_name(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Merge `user` into `merged`, rejecting keys that `base` does not have and
/// values whose TOML kind differs from the base (sections vs values).
fn merge(
    base: &Table,
    merged: &mut Table,
    user: &Table,
    prefix: &str,
    origins: &mut Origins,
    locate: &dyn Fn(&str) -> String,
) -> Result<(), CaseError> {
    merge_in(base, base, merged, user, prefix, origins, locate)
}

/// [`merge`] of the section `base` of the case `root`.
fn merge_in(
    root: &Table,
    base: &Table,
    merged: &mut Table,
    user: &Table,
    prefix: &str,
    origins: &mut Origins,
    locate: &dyn Fn(&str) -> String,
) -> Result<(), CaseError> {
    for (k, v) in user {
        let full = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        let Some(b) = base.get(k) else {
            return Err(CaseError::UnknownKey {
                origin: locate(&full),
                key: full.clone(),
                hint: suggestion(&full, root, prefix),
            });
        };
        match (b, v) {
            (Value::Table(bt), Value::Table(ut)) => {
                let mt = merged[k].as_table_mut().expect("merged mirrors base");
                merge_in(root, bt, mt, ut, &full, origins, locate)?;
            }
            (Value::Table(_), _) => {
                return Err(CaseError::Invalid {
                    origin: locate(&full),
                    key: full.clone(),
                    value: v.to_string(),
                    allowed: format!("`{full}` is a section ([{full}]), not a value"),
                })
            }
            (_, Value::Table(_)) => {
                return Err(CaseError::Invalid {
                    origin: locate(&full),
                    key: full.clone(),
                    value: "a table".into(),
                    allowed: "expected a value, not a section".into(),
                })
            }
            _ => {
                merged.insert(k.clone(), v.clone());
                origins.insert(full.clone(), locate(&full));
            }
        }
    }
    Ok(())
}

fn apply_override(
    base: &Table,
    merged: &mut Table,
    text: &str,
    origins: &mut Origins,
) -> Result<(), CaseError> {
    let Some((key, raw)) = text.split_once('=') else {
        return Err(CaseError::BadOverride { text: text.into() });
    };
    let key = key.trim();
    let raw = raw.trim();
    if key.is_empty() {
        return Err(CaseError::BadOverride { text: text.into() });
    }
    // A value is read as TOML (numbers, booleans, quoted strings); anything
    // else is taken as a bare string (`turbulence.model=laminar`).
    let value = format!("v = {raw}")
        .parse::<Table>()
        .ok()
        .and_then(|t| t.get("v").cloned())
        .filter(|v| !v.is_table())
        .unwrap_or_else(|| Value::String(raw.to_string()));
    let mut user = Table::new();
    let parts: Vec<&str> = key.split('.').collect();
    {
        let mut cur = &mut user;
        for p in &parts[..parts.len() - 1] {
            cur = cur
                .entry(p.to_string())
                .or_insert_with(|| Value::Table(Table::new()))
                .as_table_mut()
                .expect("fresh table");
        }
        cur.insert(parts[parts.len() - 1].to_string(), value);
    }
    let origin = format!("--set {text}");
    merge(base, merged, &user, "", origins, &|_| origin.clone())
}

/// "did you mean" hint over every key of the case, not only the section
/// of the typo: a key with the same name in another section first
/// (`flow.grain_diameter` -> `bed.grain_diameter`, `depth` -> `flow.depth`),
/// else the nearest full key by edit distance.
fn suggestion(full: &str, base: &Table, prefix: &str) -> String {
    let mut all: Vec<String> = Vec::new();
    for (s, v) in base {
        match v {
            Value::Table(t) => {
                all.push(s.clone());
                all.extend(t.keys().map(|k| format!("{s}.{k}")));
            }
            _ => all.push(s.clone()),
        }
    }
    let leaf = full.rsplit('.').next().unwrap_or(full);
    if let Some(c) = all
        .iter()
        .find(|c| c.as_str() != full && c.rsplit('.').next() == Some(leaf) && c.contains('.'))
    {
        return format!("; did you mean `{c}`?");
    }
    let best = all
        .iter()
        .map(|c| (levenshtein(full, c), c))
        .min_by_key(|(d, _)| *d);
    match best {
        Some((d, c)) if d <= (full.len() / 2).max(3) => format!("; did you mean `{c}`?"),
        _ => {
            // list the keys of the section the typo is in (or the sections)
            let mut keys: Vec<&str> = all
                .iter()
                .map(String::as_str)
                .filter(|c| match prefix {
                    "" => !c.contains('.'),
                    p => c.strip_prefix(p).is_some_and(|r| r.starts_with('.')),
                })
                .collect();
            keys.truncate(20);
            format!("; valid keys here: {}", keys.join(", "))
        }
    }
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != *cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// Where each key of a TOML text is, from the parser's spans: `[section]`
/// headers, dotted keys (`flow.depth = 0.1`) and inline tables
/// (`flow = { depth = 0.1 }`) alike.
struct KeyLines<'a> {
    text: &'a str,
    doc: Option<toml_edit::ImDocument<&'a str>>,
}

impl<'a> KeyLines<'a> {
    fn of(text: &'a str) -> KeyLines<'a> {
        KeyLines {
            text,
            doc: toml_edit::ImDocument::parse(text).ok(),
        }
    }

    /// 1-based line of `section.key`, or `?` when the text does not hold it
    /// (a value derived from the file name).
    fn line(&self, full: &str) -> String {
        self.find(full)
            .map_or_else(|| "?".into(), |l| l.to_string())
    }

    fn find(&self, full: &str) -> Option<usize> {
        use toml_edit::TableLike;
        let doc = self.doc.as_ref()?;
        let mut table: &dyn TableLike = doc.as_table();
        let parts: Vec<&str> = full.split('.').collect();
        let mut span = None;
        for (i, p) in parts.iter().enumerate() {
            let (k, item) = table.get_key_value(p)?;
            span = k.span().or_else(|| item.span());
            if i + 1 < parts.len() {
                table = item.as_table_like()?;
            }
        }
        let start = span?.start.min(self.text.len());
        Some(self.text[..start].matches('\n').count() + 1)
    }
}

fn syntax_origin(origin: &str, text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            format!("{origin}:{line}")
        }
        None => origin.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SPH-only checks run after parsing and still name where the value was
    /// written: the file and line, the --set, or the paper-case default —
    /// also after `with_overrides` of other keys.
    #[test]
    fn sph_checks_name_the_file_line_of_the_key() {
        let text = "name = \"t\"\n[sph]\nparticle_spacing = 0.0041\nlength = 0.2\n";
        let c = Case::from_toml(text, "t.toml", &[]).unwrap();
        let m = c.check_sph().unwrap_err().to_string();
        assert!(m.contains("t.toml:4") && m.contains("0.2009 m"), "{m}");
        let m = c
            .with_overrides(&["flow.slope=0.003"])
            .unwrap()
            .check_sph()
            .unwrap_err()
            .to_string();
        assert!(m.contains("t.toml:4"), "{m}");
        let m = Case::from_toml(
            "name = \"t\"\n[sph]\nparticle_spacing = 0.0041\n",
            "t.toml",
            &[],
        )
        .unwrap()
        .check_sph()
        .unwrap_err()
        .to_string();
        assert!(m.contains("default (paper case)"), "{m}");
        let m = c
            .with_overrides(&["sph.length=0.3"])
            .unwrap()
            .check_sph()
            .unwrap_err()
            .to_string();
        assert!(m.contains("--set sph.length=0.3"), "{m}");
    }

    fn err(overrides: &[&str]) -> String {
        Case::paper()
            .with_overrides(overrides)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn paper_case_has_table_2_values() {
        let c = Case::paper();
        assert_eq!(c.flow.depth, 0.05);
        assert_eq!(c.flow.slope, 0.004);
        assert_eq!(c.bed.level, -0.008);
        assert_eq!(c.bed.grain_diameter, 0.024);
        assert_eq!(c.turbulence.zero_reference, -0.0035);
        assert_eq!(c.turbulence.model, TurbulenceModel::MixingLength);
        assert_eq!(c.sph.length, 0.2);
        assert!((c.column_height() - 0.058).abs() < 1e-15);
    }

    #[test]
    fn round_trip_through_toml_is_identity() {
        let c = Case::paper();
        let again = Case::from_toml(&c.to_toml(), "rt", &[]).unwrap();
        assert_eq!(c, again);
        assert_eq!(c.hash(), again.hash());
        let other = c.with_overrides(&["flow.slope=0.003"]).unwrap();
        assert_ne!(c.hash(), other.hash());
    }

    #[test]
    fn overrides_parse_numbers_and_bare_strings() {
        let c = Case::paper()
            .with_overrides(&[
                "flow.depth=0.1",
                "turbulence.model=laminar",
                "column.cells=50",
            ])
            .unwrap();
        assert_eq!(c.flow.depth, 0.1);
        assert_eq!(c.turbulence.model, TurbulenceModel::Laminar);
        assert_eq!(c.column.cells, 50);
    }

    #[test]
    fn negative_depth_names_key_and_range() {
        let m = err(&["flow.depth=-0.05"]);
        assert!(m.contains("flow.depth") && m.contains("--set"), "{m}");
        assert!(m.contains("0 < flow.depth"), "{m}");
    }

    #[test]
    fn unknown_key_suggests_nearest() {
        let m = err(&["flow.dept=0.1"]);
        assert!(m.contains("unknown key `flow.dept`"), "{m}");
        assert!(m.contains("did you mean `flow.depth`"), "{m}");
    }

    #[test]
    fn unknown_key_in_file_names_line() {
        let text = "name = \"x\"\n[flow]\ndepth = 0.05\nslop = 0.001\n";
        let m = Case::from_toml(text, "x.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(m.starts_with("x.toml:4"), "{m}");
        assert!(m.contains("flow.slope"), "{m}");
    }

    #[test]
    fn non_numeric_value_rejected() {
        let m = err(&["flow.depth=abc"]);
        assert!(
            m.contains("flow.depth") && m.contains("expected a number"),
            "{m}"
        );
    }

    #[test]
    fn drag_zone_above_surface_rejected() {
        let m = err(&["bed.roughness_height=0.1"]);
        assert!(
            m.contains("bed.roughness_height") && m.contains("drag zone"),
            "{m}"
        );
    }

    #[test]
    fn zero_reference_above_surface_rejected() {
        let m = err(&["turbulence.zero_reference=0.06"]);
        assert!(
            m.contains("turbulence.zero_reference") && m.contains("< 0.05"),
            "{m}"
        );
    }

    #[test]
    fn bad_choice_lists_allowed() {
        let m = err(&["turbulence.model=kepsilon"]);
        assert!(m.contains("\"mixing-length\", \"sps\", \"laminar\""), "{m}");
    }

    #[test]
    fn length_must_be_whole_number_of_spacings() {
        let c = Case::paper()
            .with_overrides(&["sph.length=0.2003"])
            .unwrap();
        let m = c.check_sph().unwrap_err().to_string();
        assert!(
            m.contains("sph.length") && m.contains("whole number"),
            "{m}"
        );
    }

    #[test]
    fn too_coarse_particles_rejected() {
        let c = Case::paper()
            .with_overrides(&["sph.particle_spacing=0.01"])
            .unwrap();
        let m = c.check_sph().unwrap_err().to_string();
        assert!(m.contains("at least 10 particles"), "{m}");
    }

    #[test]
    fn syntax_error_names_line() {
        let m = Case::from_toml("name = \"x\"\n[flow\n", "bad.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(m.starts_with("bad.toml:2"), "{m}");
    }

    #[test]
    fn bad_override_syntax() {
        assert!(err(&["flow.depth"]).contains("expected KEY=VALUE"));
    }

    #[test]
    fn wall_layers_cover_support() {
        let c = Case::paper();
        let cubic = c
            .with_overrides(&["sph.kernel=cubic", "sph.smoothing_ratio=1.3"])
            .unwrap();
        assert_eq!(cubic.wall_layers(), 3);
        assert_eq!(
            c.with_overrides(&["sph.smoothing_ratio=2.0"])
                .unwrap()
                .wall_layers(),
            4
        );
        assert_eq!(
            c.with_overrides(&["sph.smoothing_ratio=2.4"])
                .unwrap()
                .wall_layers(),
            5
        );
    }

    /// Every value of every choice key reads back as itself from its name,
    /// and the error message lists the names.
    #[test]
    fn choice_names_round_trip() {
        let c = Case::paper();
        for m in TurbulenceModel::ALL {
            let k = format!("turbulence.model={}", m.name());
            assert_eq!(c.with_overrides(&[&k]).unwrap().turbulence.model, *m);
        }
        for i in Integrator::ALL {
            let k = format!("sph.integrator={}", i.name());
            assert_eq!(c.with_overrides(&[&k]).unwrap().sph.integrator, *i);
        }
        for p in PressureGradient::ALL {
            let k = format!("sph.pressure_gradient={}", p.name());
            assert_eq!(c.with_overrides(&[&k]).unwrap().sph.pressure_gradient, *p);
        }
        assert_eq!(KernelKind::Wendland.name(), "wendland");
        assert_eq!(
            choices("sph.pressure_gradient"),
            "\"paper\", \"difference\", \"hydrostatic-split\""
        );
        let e = c.with_overrides(&["sph.wall=x"]).unwrap_err().to_string();
        assert!(e.contains("\"adami\", \"dbc\""), "{e}");
    }

    /// The named levels of the paper case (cases/kazemi2017.toml:
    /// z_b = -8 mm, R_k = 12 mm, H = 50 mm; d_p = 2 mm, h = 2 d_p).
    #[test]
    fn named_levels_of_the_paper_case() {
        let c = Case::paper()
            .with_overrides(&["sph.particle_spacing=0.002", "sph.smoothing_ratio=2"])
            .unwrap();
        assert_eq!(c.support(), 0.008);
        assert!((c.drag_top() - 0.004).abs() < 1e-15);
        assert_eq!(c.drag().top, c.drag_top());
        assert!((c.surface_band() - 0.042).abs() < 1e-15);
        assert!(c.surface_band() < c.flow.depth && c.drag_top() < c.surface_band());
    }

    /// Only d_s = 24 mm given: the derived geometry is the paper's Table 2
    /// (R_k = 12 mm, z_b = −8 mm, z_m = −3.5 mm), the values read from the
    /// paper, not from the rule.
    #[test]
    fn grain_diameter_alone_gives_the_paper_geometry() {
        let c = Case::from_toml(
            "name = \"g\"\n[bed]\ngrain_diameter = 0.024\n",
            "g.toml",
            &[],
        )
        .unwrap();
        assert!((c.bed.roughness_height - 0.012).abs() < 1e-12);
        assert!((c.bed.level + 0.008).abs() < 1e-12);
        assert!((c.turbulence.zero_reference + 0.0035).abs() < 1e-12);
        for k in GRAIN_DERIVED_KEYS {
            assert!(c.origins.is_derived(k), "{k}");
        }
        assert!(!c.origins.is_derived("bed.grain_diameter"));
    }

    /// Explicit keys win, in the file or on the command line; z_m follows
    /// the explicit bed level; a case without d_s derives nothing.
    #[test]
    fn explicit_bed_keys_win_over_the_grain_rule() {
        let text =
            "name = \"g\"\n[flow]\ndepth = 1.5\n[bed]\ngrain_diameter = 0.06\nlevel = -0.03\n";
        let c = Case::from_toml(text, "g.toml", &["bed.roughness_height=0.02"]).unwrap();
        assert_eq!(c.bed.level, -0.03);
        assert_eq!(c.bed.roughness_height, 0.02);
        assert!((c.turbulence.zero_reference - (-0.03 + 0.1875 * 0.06)).abs() < 1e-12);
        assert!(c.origins.is_derived("turbulence.zero_reference"));
        assert!(!c.origins.is_derived("bed.level"));
        let c = Case::from_toml(
            "name = \"g\"\n",
            "g.toml",
            &["bed.grain_diameter=0.06", "flow.depth=1"],
        )
        .unwrap();
        assert!((c.bed.level + 0.02).abs() < 1e-12, "{}", c.bed.level);
        // derived values survive a round trip and later overrides
        let again = c.with_overrides(&["flow.slope=0.001"]).unwrap();
        assert_eq!(again.bed, c.bed);
        assert!(again.origins.is_derived("bed.level"));
        let p = Case::from_toml("name = \"g\"\n[flow]\ndepth = 0.1\n", "g.toml", &[]).unwrap();
        assert_eq!(p.bed, Case::paper().bed);
    }

    /// A derived value that breaks a rule is reported with its origin.
    #[test]
    fn derived_geometry_errors_name_the_rule() {
        let m = Case::from_toml("name = \"g\"\n[bed]\ngrain_diameter = 0.6\n", "g.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(m.contains("derived from bed.grain_diameter = 0.6 m"), "{m}");
        assert!(m.contains("bed.roughness_height"), "{m}");
    }

    #[test]
    fn partial_file_takes_paper_defaults() {
        let c = Case::from_toml("name = \"deep\"\n[flow]\ndepth = 0.1\n", "d.toml", &[]).unwrap();
        assert_eq!(c.flow.depth, 0.1);
        assert_eq!(c.flow.slope, 0.004);
    }
}

#[cfg(test)]
mod hardening_tests {
    use super::*;

    fn file_err(text: &str) -> String {
        Case::from_toml(text, "c.toml", &[])
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn dotted_keys_and_inline_tables_have_lines() {
        let m = file_err("name = \"x\"\n\nflow.depth = -0.1\n");
        assert!(m.starts_with("c.toml:3:"), "{m}");
        let m = file_err("name = \"x\"\nflow = { slope = 0.001, dept = 0.1 }\n");
        assert!(
            m.starts_with("c.toml:2:") && m.contains("flow.depth"),
            "{m}"
        );
        let m = file_err("name = \"x\"\n[bed]\nlevel = -0.01\n[flow]\n\n  depth   =  -1\n");
        assert!(m.starts_with("c.toml:6:"), "{m}");
    }

    #[test]
    fn did_you_mean_searches_every_section() {
        let m = file_err("[flow]\ngrain_diameter = 0.03\n");
        assert!(m.contains("did you mean `bed.grain_diameter`"), "{m}");
        let m = file_err("depth = 0.3\n");
        assert!(m.contains("did you mean `flow.depth`"), "{m}");
        let m = file_err("[flow]\nslpoe = 0.3\n");
        assert!(m.contains("did you mean `flow.slope`"), "{m}");
    }

    #[test]
    fn zero_reference_at_or_above_drag_zone_top_refused() {
        let paper = Case::paper();
        for zm in ["0.006", "0.004"] {
            let m = paper
                .with_overrides(&[&format!("turbulence.zero_reference={zm}")])
                .unwrap_err()
                .to_string();
            assert!(
                m.contains("turbulence.zero_reference") && m.contains("-0.008 <= z_m < 0.004 m"),
                "{m}"
            );
        }
        assert!(paper
            .with_overrides(&["turbulence.zero_reference=-0.001"])
            .is_ok());
        // not a mixing-length case: z_m is not used
        assert!(paper
            .with_overrides(&["turbulence.zero_reference=0.006", "turbulence.model=sps"])
            .is_ok());
    }

    #[test]
    fn empty_file_refused_and_name_from_stem() {
        let dir = std::env::temp_dir().join(format!("roughbed-case-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let empty = dir.join("empty.toml");
        std::fs::write(&empty, "# nothing\n\n").unwrap();
        let m = Case::from_file(&empty, &[]).unwrap_err().to_string();
        assert!(m.contains("sets no keys"), "{m}");
        let p = dir.join("my reach.toml");
        std::fs::write(&p, "[flow]\ndepth = 0.1\n").unwrap();
        let c = Case::from_file(&p, &[]).unwrap();
        assert_eq!(c.name, "my_reach");
        assert!(c.description.contains("my reach.toml"), "{}", c.description);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
