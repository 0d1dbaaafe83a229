//! The bounds table: every key of a case with its type, allowed range and
//! unit, and the consistency checks between keys, applied to the merged
//! TOML table ([`Case::from_table`]).

use toml::{Table, Value};

use super::choice::{quoted, Choice};
use super::grain::Derived;
use super::origin::{origin_of, Origins};
use super::schema::KeyOrigins;
use super::{
    tidy, Bed, Case, CaseError, ColumnSettings, Flow, Gates, SphSettings, Turbulence,
    TurbulenceModel, VerifySettings,
};

impl Case {
    /// The merged case table read into a [`Case`]: every key with its allowed
    /// range (one row each, below), then the checks between keys (drag zone
    /// inside the column, `z_m` below the drag-zone top for the mixing
    /// length, averaging before the end). The keys in `derived` (the
    /// grain-size rule's) are read from there instead of the table.
    pub(super) fn from_table(
        t: &Table,
        derived: &Derived,
        origins: &Origins,
    ) -> Result<Case, CaseError> {
        let r = Reader {
            t,
            derived: derived
                .iter()
                .map(|(k, v)| (*k, Value::Float(*v)))
                .collect(),
            origins,
        };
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
            drag_spreading: r.choice("sph.drag_spreading")?,
            keps_wall: r.choice("sph.keps_wall")?,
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
        let gates = |section: &str| -> Result<Gates, CaseError> {
            let key = |k: &str| format!("{section}.{k}");
            Ok(Gates {
                e_u: r.num(&key("e_u"), Open(0.0), Closed(10.0), "-")?,
                e_tau: r.num(&key("e_tau"), Open(0.0), Closed(10.0), "-")?,
                steadiness: r.num(&key("steadiness"), Open(0.0), Closed(10.0), "-")?,
                e_u_column: r.num(&key("e_u_column"), Open(0.0), Closed(10.0), "-")?,
                max_deviation: r.num(&key("max_deviation"), Open(0.0), Closed(10.0), "-")?,
                e_u_closure: r.num(&key("e_u_closure"), Open(0.0), Closed(10.0), "-")?,
            })
        };
        let verify = VerifySettings {
            gates: gates("verify")?,
            quick: gates("verify.quick")?,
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
    /// The values of the grain-size rule, which replace the table's.
    derived: std::collections::BTreeMap<&'static str, Value>,
    origins: &'a Origins,
}

impl Reader<'_> {
    fn get(&self, key: &str) -> &Value {
        if let Some(v) = self.derived.get(key) {
            return v;
        }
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
        origin_of(self.origins, key).to_string()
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

    fn choice<T: Choice>(&self, key: &str) -> Result<T, CaseError> {
        let allowed = quoted(T::ALL);
        let s = match self.get(key) {
            Value::String(s) => s.clone(),
            _ => return Err(self.invalid(key, format!("expected one of {allowed}"))),
        };
        T::deserialize(Value::String(s))
            .map_err(|_| self.invalid(key, format!("expected one of {allowed}")))
    }
}
