//! Pressure grids: one pressure per cell, as a tactile array reports it.

use super::WeightedSegment;
use crate::geometry::{Vec2, clip_to_box, twice_signed_area};
use crate::mechanics::MechanicsError;

use crate::geometry::pad::{PAD_PITCH_MM, PAD_TAXELS};

/// A grid of cells with uniform pressure each. Cell (r, c) covers
/// [x₀ + c·pitch, x₀ + (c+1)·pitch] × [y₀ + r·pitch, y₀ + (r+1)·pitch]: row index along y,
/// column index along x, as in the pad frame of ARCHITECTURE.md.
#[derive(Debug, Clone, PartialEq)]
pub struct PressureGrid {
    rows: usize,
    cols: usize,
    pitch: f64,
    origin: Vec2,
    values: Vec<f64>,
}

impl PressureGrid {
    /// A grid from row-major `values` (row 0 first).
    pub fn new(
        rows: usize,
        cols: usize,
        pitch: f64,
        origin: Vec2,
        values: Vec<f64>,
    ) -> Result<Self, MechanicsError> {
        if values.len() != rows * cols || rows == 0 || cols == 0 {
            return Err(MechanicsError::GridSize {
                rows,
                cols,
                expected: rows * cols,
                got: values.len(),
            });
        }
        if !(pitch.is_finite() && pitch > 0.0) {
            return Err(MechanicsError::BadPitch(pitch));
        }
        if let Some(bad) = values.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
            return Err(MechanicsError::BadPressure(*bad));
        }
        Ok(Self {
            rows,
            cols,
            pitch,
            origin,
            values,
        })
    }

    /// A 44×44 pad grid (1.27 mm pitch, origin at the pad corner) from row-major values.
    pub fn pad(values: Vec<f64>) -> Result<Self, MechanicsError> {
        Self::new(
            PAD_TAXELS,
            PAD_TAXELS,
            PAD_PITCH_MM,
            Vec2::new(0.0, 0.0),
            values,
        )
    }

    /// A grid whose cell (r, c) has pressure `pressure(r, c)`.
    pub fn from_fn(
        rows: usize,
        cols: usize,
        pitch: f64,
        origin: Vec2,
        mut pressure: impl FnMut(usize, usize) -> f64,
    ) -> Result<Self, MechanicsError> {
        let values = (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .map(|(r, c)| pressure(r, c))
            .collect();
        Self::new(rows, cols, pitch, origin, values)
    }

    /// The polygon rasterised onto the grid: each cell's pressure is `pressure` times the
    /// exact fraction of the cell the polygon covers (polygon ∩ square by clipping).
    pub fn rasterise_polygon(
        rows: usize,
        cols: usize,
        pitch: f64,
        origin: Vec2,
        polygon: &[Vec2],
        pressure: f64,
    ) -> Result<Self, MechanicsError> {
        Self::from_fn(rows, cols, pitch, origin, |r, c| {
            pressure * covered_fraction(polygon, origin, pitch, r, c)
        })
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    pub fn pitch(&self) -> f64 {
        self.pitch
    }

    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// The pressure of cell (r, c), zero outside the grid.
    pub fn value(&self, r: isize, c: isize) -> f64 {
        if r < 0 || c < 0 || r as usize >= self.rows || c as usize >= self.cols {
            0.0
        } else {
            self.values[r as usize * self.cols + c as usize]
        }
    }

    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub(crate) fn scaled(&self, factor: f64) -> Self {
        Self {
            values: self.values.iter().map(|v| v * factor).collect(),
            ..self.clone()
        }
    }

    /// Whether `p` is inside the loaded support, farther than `tolerance` from its edge:
    /// every cell within `tolerance` of p must carry pressure.
    pub(crate) fn contains_strictly(&self, p: Vec2, tolerance: f64) -> bool {
        let local = (p - self.origin) / self.pitch;
        let t = tolerance / self.pitch;
        let (c0, c1) = (
            (local.x - t).floor() as isize,
            (local.x + t).floor() as isize,
        );
        let (r0, r1) = (
            (local.y - t).floor() as isize,
            (local.y + t).floor() as isize,
        );
        let mut any = false;
        for r in r0..=r1 {
            for c in c0..=c1 {
                if self.value(r, c) <= 0.0 {
                    return false;
                }
                any = true;
            }
        }
        any
    }

    /// The grid as weighted boundary edges: a cell edge carries the pressure jump across
    /// it (left minus right, for the edge's direction), so interior edges between equal
    /// pressures vanish; equal neighbouring jumps along a grid line merge into one edge.
    pub(crate) fn weighted_edges(&self) -> Vec<WeightedSegment> {
        let mut edges = Vec::new();
        let p = self.pitch;
        let o = self.origin;
        // Horizontal lines y = y₀ + r·p, directed +x: the cell above is on the left.
        for r in 0..=self.rows as isize {
            let y = o.y + r as f64 * p;
            push_runs(
                &mut edges,
                self.cols,
                |c| self.value(r, c as isize) - self.value(r - 1, c as isize),
                |c| Vec2::new(o.x + c as f64 * p, y),
            );
        }
        // Vertical lines x = x₀ + c·p, directed +y: the cell to the left (c − 1) is on the left.
        for c in 0..=self.cols as isize {
            let x = o.x + c as f64 * p;
            push_runs(
                &mut edges,
                self.rows,
                |r| self.value(r as isize, c - 1) - self.value(r as isize, c),
                |r| Vec2::new(x, o.y + r as f64 * p),
            );
        }
        edges
    }
}

/// The exact fraction of cell (r, c) of a grid at `origin` with `pitch` that `polygon`
/// covers (polygon ∩ square by clipping).
pub fn covered_fraction(polygon: &[Vec2], origin: Vec2, pitch: f64, r: usize, c: usize) -> f64 {
    let x0 = origin.x + c as f64 * pitch;
    let y0 = origin.y + r as f64 * pitch;
    let piece = clip_to_box(polygon, x0, x0 + pitch, y0, y0 + pitch);
    if piece.len() < 3 {
        return 0.0;
    }
    ((0.5 * twice_signed_area(&piece)).abs() / (pitch * pitch)).min(1.0)
}

/// Append the runs of equal non-zero `jump(i)` for i in 0..n as edges from `at(start)` to
/// `at(end)`.
fn push_runs(
    edges: &mut Vec<WeightedSegment>,
    n: usize,
    jump: impl Fn(usize) -> f64,
    at: impl Fn(usize) -> Vec2,
) {
    let mut start = 0;
    while start < n {
        let w = jump(start);
        let mut end = start + 1;
        while end < n && jump(end) == w {
            end += 1;
        }
        if w != 0.0 {
            edges.push(WeightedSegment {
                a: at(start),
                b: at(end),
                weight: w,
            });
        }
        start = end;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::ContactRegion;

    #[test]
    fn uniform_block_collapses_to_its_four_sides() {
        let grid = PressureGrid::from_fn(6, 8, 1.0, Vec2::new(0.0, 0.0), |r, c| {
            if (1..4).contains(&r) && (2..7).contains(&c) {
                2.0
            } else {
                0.0
            }
        })
        .unwrap();
        assert_eq!(grid.weighted_edges().len(), 4);
        let region = ContactRegion::grid(grid).unwrap();
        assert!((region.load() - 2.0 * 15.0).abs() < 1e-12);
        assert!((region.centre_of_pressure() - Vec2::new(4.5, 2.5)).norm() < 1e-12);
    }

    #[test]
    fn rasterised_square_keeps_its_area() {
        let square: Vec<Vec2> = [(3.3, 4.1), (20.0, 6.0), (18.0, 22.5), (1.0, 20.0)]
            .iter()
            .map(|&(x, y)| Vec2::new(x, y))
            .collect();
        let grid = PressureGrid::rasterise_polygon(44, 44, 1.27, Vec2::new(0.0, 0.0), &square, 1.0)
            .unwrap();
        let exact = 0.5 * twice_signed_area(&square);
        let region = ContactRegion::grid(grid).unwrap();
        assert!((region.load() - exact).abs() < 1e-9 * exact);
    }

    #[test]
    fn wrong_sizes_are_refused() {
        assert!(PressureGrid::pad(vec![1.0; 10]).is_err());
        assert!(PressureGrid::new(2, 2, 0.0, Vec2::new(0.0, 0.0), vec![1.0; 4]).is_err());
        assert!(
            PressureGrid::new(2, 2, 1.0, Vec2::new(0.0, 0.0), vec![1.0, -1.0, 1.0, 1.0]).is_err()
        );
    }
}
