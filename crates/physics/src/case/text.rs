//! The case as text: TOML (with where each value came from), its hash, the
//! one-line scheme summary of reports and `Display`.

use std::fmt;

use super::{
    Case, DragSpreading, Integrator, KepsWall, KernelCorrection, KernelKind, PressureGradient,
    WallKind,
};

impl Case {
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
        // the options off their defaults only, so that the line of a default
        // run stays as it was
        let drag = match s.drag_spreading {
            DragSpreading::Point => "",
            DragSpreading::OneSided => ", drag spread over the zone (one-sided)",
            DragSpreading::ZoneVelocity => ", drag at the zone-averaged velocity",
        };
        let keps = match s.keps_wall {
            KepsWall::FirstRow => "",
            KepsWall::WallCell => ", k-ε wall function at the column's wall cell",
        };
        format!(
            "{kernel}, h = {} d_p, {pressure}{correction}, shifting {}, δ-SPH {}, {wall} walls, \
             c0 = {} m/s, {integrator}{drag}{keps}",
            s.smoothing_ratio, s.shifting, s.density_diffusion, s.sound_speed
        )
    }
}

impl fmt::Display for Case {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} — {}", self.name, self.description)
    }
}
