//! Finite-volume grid over the water column z_b..H.
//!
//! Entry point: [`Grid::for_case`]. Cells are numbered from the bed up; face
//! `k` is the lower face of cell `k`, face 0 is the bed (u = 0) and face `N`
//! the free surface (zero stress).
//!
//! `column.stretching` = β (-) controls the clustering:
//!
//! ```text
//! β = 0 : uniform cells over z_b..H
//! β > 0 : two blocks with a face exactly at the drag-zone top z_t = z_b + R_k
//!         block 1, z_b..z_t : two-sided tanh map, cells cluster at the bed and at z_t
//!             x(ξ) = ½ [1 + tanh(β (ξ − ½)) / tanh(β/2)]
//!         block 2, z_t..H   : one-sided tanh map, cells cluster at z_t
//!             x(ξ) = 1 + tanh(β (ξ − 1)) / tanh(β)
//!         block 1 gets the share  sqrt(R_k / (H − z_b))  of the cells (at least 2).
//!         Without a drag zone (C_d = 0 or R_k = 0) one block clusters at the bed.
//! ```
//!
//! The maps are smooth in ξ, so the scheme stays second order in N for a
//! fixed β.

use physics::Case;

/// Cell-centred grid: `faces.len() = centres.len() + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Face heights z_{k} (m), increasing, `faces[0] = z_b`, `faces[N] = H`.
    pub faces: Vec<f64>,
    /// Cell-centre heights (m), midpoints of the faces.
    pub centres: Vec<f64>,
    /// Cell widths Δz_i (m).
    pub widths: Vec<f64>,
}

impl Grid {
    /// Grid from face heights (must be strictly increasing, at least 2 faces).
    pub fn from_faces(faces: Vec<f64>) -> Grid {
        debug_assert!(faces.len() >= 2);
        let centres = faces.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        let widths = faces.windows(2).map(|w| w[1] - w[0]).collect();
        Grid {
            faces,
            centres,
            widths,
        }
    }

    /// `n` uniform cells over `lo..hi`.
    pub fn uniform(lo: f64, hi: f64, n: usize) -> Grid {
        let n = n.max(1);
        let dz = (hi - lo) / n as f64;
        let mut faces: Vec<f64> = (0..=n).map(|k| lo + dz * k as f64).collect();
        faces[n] = hi;
        Grid::from_faces(faces)
    }

    /// The grid of a case: `column.cells` cells, `column.stretching` = β
    /// (see the module docs).
    pub fn for_case(case: &Case) -> Grid {
        Grid::stretched(
            case.bed.level,
            Grid::drag_edge(case),
            case.flow.depth,
            case.column.cells,
            case.column.stretching,
        )
    }

    /// The drag-zone top z_b + R_k (m) if there is a drag zone strictly
    /// inside the column.
    pub fn drag_edge(case: &Case) -> Option<f64> {
        let drag = case.drag();
        if drag.coefficient > 0.0 && drag.top > case.bed.level && drag.top < case.flow.depth {
            Some(drag.top)
        } else {
            None
        }
    }

    /// `n` cells over `lo..hi`, clustered with strength `beta` towards `lo`
    /// and towards the interior edge `edge` (a face is placed exactly there).
    pub fn stretched(lo: f64, edge: Option<f64>, hi: f64, n: usize, beta: f64) -> Grid {
        let n = n.max(2);
        if beta <= 0.0 {
            return Grid::uniform(lo, hi, n);
        }
        let mut faces = Vec::with_capacity(n + 1);
        match edge {
            Some(zt) if n >= 4 => {
                let share = ((zt - lo) / (hi - lo)).sqrt();
                let n1 = ((n as f64 * share).round() as usize).clamp(2, n - 2);
                let n2 = n - n1;
                for k in 0..n1 {
                    let xi = k as f64 / n1 as f64;
                    faces.push(lo + (zt - lo) * two_sided(xi, beta));
                }
                for k in 0..=n2 {
                    let xi = k as f64 / n2 as f64;
                    faces.push(zt + (hi - zt) * one_sided(xi, beta));
                }
            }
            _ => {
                for k in 0..=n {
                    let xi = k as f64 / n as f64;
                    faces.push(lo + (hi - lo) * one_sided(xi, beta));
                }
            }
        }
        faces[0] = lo;
        faces[n] = hi;
        Grid::from_faces(faces)
    }

    /// Number of cells N.
    pub fn cells(&self) -> usize {
        self.centres.len()
    }

    /// Bed level z_b (m).
    pub fn bottom(&self) -> f64 {
        self.faces[0]
    }

    /// Surface level H (m).
    pub fn top(&self) -> f64 {
        self.faces[self.faces.len() - 1]
    }
}

/// One-sided tanh map of [0, 1] onto itself, clustered at 0.
fn one_sided(xi: f64, beta: f64) -> f64 {
    if beta < 1e-6 {
        return xi;
    }
    1.0 + (beta * (xi - 1.0)).tanh() / beta.tanh()
}

/// Two-sided tanh map of [0, 1] onto itself, clustered at both ends.
fn two_sided(xi: f64, beta: f64) -> f64 {
    if beta < 1e-6 {
        return xi;
    }
    0.5 * (1.0 + (beta * (xi - 0.5)).tanh() / (0.5 * beta).tanh())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_grid_is_uniform() {
        let g = Grid::uniform(-1.0, 1.0, 4);
        assert_eq!(g.faces, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(g.widths, vec![0.5; 4]);
    }

    #[test]
    fn stretched_grid_has_face_at_edge_and_is_monotone() {
        let g = Grid::stretched(-0.008, Some(0.004), 0.05, 300, 2.0);
        assert_eq!(g.cells(), 300);
        assert!(g.faces.windows(2).all(|w| w[1] > w[0]));
        assert!(g.faces.contains(&0.004));
        assert_eq!(g.bottom(), -0.008);
        assert_eq!(g.top(), 0.05);
        // clustered: the bed cell is smaller than the mean cell
        assert!(g.widths[0] < 0.058 / 300.0);
        let sum: f64 = g.widths.iter().sum();
        assert!((sum - 0.058).abs() < 1e-15);
    }

    #[test]
    fn zero_stretching_is_uniform() {
        let a = Grid::stretched(0.0, Some(0.3), 1.0, 10, 0.0);
        assert_eq!(a, Grid::uniform(0.0, 1.0, 10));
    }
}
