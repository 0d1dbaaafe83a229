//! The consistency checks only the SPH model needs.

use super::{tidy, Case, CaseError};

impl Case {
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
}
