//! The choice keys of a case (`turbulence.model`, `sph.kernel`, ...). Each
//! value is spelt once, as its variant name: serde spells it in kebab case
//! in case files (`MeanDrift` is `"mean-drift"`), [`value_name`] gives that
//! spelling to error messages, reports and the CLI, and `ALL` (the order
//! error messages list the values in) is the declaration order.

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use toml::Value;

/// The spelling of a choice value in a case file: its serde name, the one
/// definition of it (error messages, reports and the CLI use this).
pub fn value_name<T: Serialize>(v: &T) -> String {
    match Value::try_from(v) {
        Ok(Value::String(s)) => s,
        other => panic!("a choice value serialises to a string, got {other:?}"),
    }
}

/// A choice enum: every value, for the parser's messages ([`quoted`]).
pub(super) trait Choice: Copy + Serialize + DeserializeOwned + 'static {
    /// Every value, in declaration order.
    const ALL: &'static [Self];
}

/// The values of a choice key as error messages list them:
/// `"cubic", "wendland"`.
pub(super) fn quoted<T: Serialize>(all: &[T]) -> String {
    all.iter()
        .map(|v| format!("\"{}\"", value_name(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Declares a choice enum with its serde spelling, `ALL` (every value, in
/// declaration order) and `name()` ([`value_name`]).
macro_rules! choice {
    (
        $(#[$meta:meta])*
        pub enum $t:ident {
            $($(#[$vmeta:meta])* $v:ident,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(rename_all = "kebab-case")]
        pub enum $t {
            $($(#[$vmeta])* $v,)+
        }

        impl $t {
            /// Every value, in the order error messages list them.
            pub const ALL: &'static [$t] = &[$($t::$v),+];
            /// The spelling in a case file ([`value_name`]).
            pub fn name(self) -> String {
                value_name(&self)
            }
        }

        impl Choice for $t {
            const ALL: &'static [$t] = $t::ALL;
        }
    };
}

choice! {
    /// Turbulence closure (`turbulence.model`).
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
}

choice! {
    /// SPH kernel (`sph.kernel`).
    pub enum KernelKind {
        /// Cubic B-spline, 2-D normalisation 10/(7π h²), support 2h.
        Cubic,
        /// Wendland C2, 2-D normalisation 7/(4π h²), support 2h.
        Wendland,
    }
}

choice! {
    /// Wall treatment of the bed (`sph.wall`).
    pub enum WallKind {
        /// Generalised wall boundary of Adami, Hu & Adams (2012).
        Adami,
        /// Dynamic boundary particles (SPHysics / DualSPHysics DBC).
        Dbc,
    }
}

choice! {
    /// Pressure-gradient scheme (`sph.pressure_gradient`).
    pub enum PressureGradient {
        /// Symmetric form of paper eq 9: −Σ m_b (P_a/ρ_a² + P_b/ρ_b²) ∇_a W_ab.
        Paper,
        /// Difference form −Σ m_b (P_b − P_a)/(ρ_a ρ_b) ∇_a W_ab (blind to a uniform pressure).
        Difference,
        /// Symmetric form on the dynamic pressure P − ρ0 g (H − z), with the
        /// buoyancy remainder g (ρ0/ρ − 1) replacing vertical gravity.
        HydrostaticSplit,
    }
}

choice! {
    /// Kernel gradient correction (`sph.kernel_correction`).
    pub enum KernelCorrection {
        /// Plain kernel gradients.
        Off,
        /// Bonet–Lok renormalised gradient ½(L_a + L_b)∇W in the pressure term only.
        Pressure,
    }
}

choice! {
    /// Where the bed drag of the SPH model acts (`sph.drag_spreading`),
    /// docs/sph.md §3 (B.8).
    pub enum DragSpreading {
        /// On each particle inside the drag zone z_b <= z < z_b + R_k, at
        /// its own velocity: −f_d |u_a| u_a.
        Point,
        /// Each zone particle's drag spread over the fluid particles inside
        /// the zone (itself included) by their kernel weights V_a W_ab: the
        /// total drag is the point-wise one and none acts above z_b + R_k.
        OneSided,
        /// On each zone particle, at the kernel average of the velocity
        /// over the zone's particles (itself included), Σ V_b u_b W_ab /
        /// Σ V_b W_ab.
        ZoneVelocity,
    }
}

choice! {
    /// Where the SPH k-ε closure applies its wall function (`sph.keps_wall`),
    /// docs/sph.md §9 (E.5).
    pub enum KepsWall {
        /// On the first particle row (z − z_b < d_p), at the particle's own
        /// distance from the bed.
        FirstRow,
        /// Where the column places its wall cell: ε = u_k³/(κ y_P) held at
        /// y_P = 30 ν0/u* above the bed by mirror images of ε; every
        /// particle above 2 y_P transports k and ε.
        WallCell,
    }
}

choice! {
    /// Time integrator of the SPH model (`sph.integrator`), docs/sph.md §4.
    pub enum Integrator {
        /// Symplectic Euler, density first: ρ, then u with the new pressure,
        /// then x with the new velocity (one force evaluation per step).
        Symplectic,
        /// As `Symplectic`, but the positions move with the mean of the old and
        /// the new velocity, x^{n+1} = x^n + dt ½(u^n + u^{n+1}) (one force
        /// evaluation per step; docs/sph.md §4).
        MeanDrift,
        /// Monaghan's predictor–corrector (two force evaluations per step).
        PredictorCorrector,
    }
}

choice! {
    /// Initial state of an SPH run (`sph.init`).
    pub enum Init {
        /// At rest.
        Rest,
        /// `init_scale` × the steady 1-D column profile of the same case.
        Column,
    }
}
