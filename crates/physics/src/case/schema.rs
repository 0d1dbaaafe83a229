//! The case schema: its sections and fields, each with its unit, and where
//! each value came from.

use serde::{Deserialize, Serialize};

use super::origin::{origin_of, Origin, Origins};
use super::{
    DragSpreading, Init, Integrator, KepsWall, KernelCorrection, KernelKind, PressureGradient,
    TurbulenceModel, WallKind,
};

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
    /// The one definition: [`Case::drag_top`] and the closures' `Drag::top`
    /// (which is built from the case) are this.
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
    /// Where the bed drag acts (docs/sph.md §3, B.8).
    pub drag_spreading: DragSpreading,
    /// Where the k-ε closure applies its wall function (docs/sph.md §9, E.5).
    pub keps_wall: KepsWall,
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

/// `[verify]`: the gates of the cross-check harness (docs/validation.md
/// §1). The gates of `[verify]` itself ([`VerifySettings::gates`], also
/// reached as `verify.e_u` etc. through `Deref`) are those of a run of the
/// case at its own resolution; `[verify.quick]` holds the same gates for
/// the `--quick` size (d_p = 4 mm), so that each regression gate is set
/// from a measurement at the resolution it is applied at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifySettings {
    /// The gates at the case's own resolution.
    #[serde(flatten)]
    pub gates: Gates,
    /// `[verify.quick]`: the gates of a `--quick` run (d_p = 4 mm).
    pub quick: Gates,
}

impl std::ops::Deref for VerifySettings {
    type Target = Gates;
    fn deref(&self) -> &Gates {
        &self.gates
    }
}

/// One set of gates of `[verify]` or `[verify.quick]` (all dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gates {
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
    /// 1-D transient of its own closure (-), docs/validation.md §5a.
    pub e_u_closure: f64,
}

impl Gates {
    /// The key names of the gates within `[verify]` / `[verify.quick]`.
    pub const KEYS: [&'static str; 6] = [
        "e_u",
        "e_tau",
        "steadiness",
        "e_u_column",
        "max_deviation",
        "e_u_closure",
    ];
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

/// Where each key's value came from ([`Origin`] by full key), comparing
/// equal whatever it holds (a case's value does not depend on where it was
/// written).
#[derive(Debug, Clone, Default)]
pub struct KeyOrigins(pub(super) Origins);

impl PartialEq for KeyOrigins {
    fn eq(&self, _: &KeyOrigins) -> bool {
        true
    }
}

impl KeyOrigins {
    /// Where `key` came from ([`Origin::Default`] for a key no input gave).
    pub fn get(&self, key: &str) -> &Origin {
        origin_of(&self.0, key)
    }

    /// Whether `key` was derived from `bed.grain_diameter`
    /// (docs/physics.md §3.1) rather than given.
    pub fn is_derived(&self, key: &str) -> bool {
        self.get(key).is_derived()
    }

    /// Origin of `key` as printed: `file:line`, `--set ...`, derived, or
    /// "default (paper case)" for a key the case file did not set.
    pub fn of(&self, key: &str) -> String {
        self.get(key).to_string()
    }
}

impl Case {
    /// This case gated as a `--quick` run: the gates of `[verify.quick]`
    /// become its `[verify]` gates, each with its origin
    /// (docs/validation.md §1).
    pub fn with_quick_gates(&self) -> Case {
        let mut case = self.clone();
        case.verify.gates = self.verify.quick;
        for k in Gates::KEYS {
            let key = format!("verify.quick.{k}");
            let origin = Box::new(self.origins.get(&key).clone());
            case.origins
                .0
                .insert(format!("verify.{k}"), Origin::Quick { key, origin });
        }
        case
    }
}
