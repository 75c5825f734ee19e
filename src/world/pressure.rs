//! Pressure over a body's footprint: uniform (the thesis's assumption) or with a linear
//! gradient, which is how the thesis's two mechanical sources of error (§7.1.2) show up:
//! an uneven support, and a pusher above the plane whose tipping moment loads the leading
//! side.
//!
//! A linear pressure p(x) = p₀ (1 + g·(x − x̄)) (clipped at zero) is rasterised on a fine
//! grid with each cell's exact covered area, and the mechanics runs on that grid. For the
//! pusher at height h above the support, moment balance about the support's line of
//! action gives the gradient along the push d̂: ∫ p (x − x̄)·d̂ dA = μ P h, so
//! g = μ A h / I_d with I_d = ∫ ((x − x̄)·d̂)² dA (A the area, μ the support friction).

use crate::geometry::Vec2;
use crate::mechanics::region::grid::covered_fraction;
use crate::mechanics::{ContactRegion, PressureGrid};

use super::WorldError;

/// How the support presses on the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureModel {
    /// A fixed relative gradient g (per mm) in the workspace frame: p ∝ 1 + g·(x − x̄).
    pub gradient_per_mm: Vec2,
    /// The pusher's height above the support (mm); 0 puts it in the plane.
    pub pusher_height_mm: f64,
    /// The support's friction coefficient (only the pusher-height effect uses it).
    pub support_mu: f64,
    /// Cell size of the grid a non-uniform pressure is rasterised on (mm).
    pub grid_pitch_mm: f64,
}

impl Default for PressureModel {
    fn default() -> Self {
        Self {
            gradient_per_mm: Vec2::zeros(),
            pusher_height_mm: 0.0,
            support_mu: 0.3,
            grid_pitch_mm: 1.0,
        }
    }
}

impl PressureModel {
    /// Uniform pressure: the thesis's assumption.
    pub fn is_uniform(&self) -> bool {
        self.gradient_per_mm == Vec2::zeros() && self.pusher_height_mm == 0.0
    }

    pub fn validate(&self) -> Result<(), WorldError> {
        let ok = self.gradient_per_mm.iter().all(|v| v.is_finite())
            && self.pusher_height_mm.is_finite()
            && self.pusher_height_mm >= 0.0
            && self.support_mu.is_finite()
            && self.support_mu >= 0.0
            && self.grid_pitch_mm.is_finite()
            && self.grid_pitch_mm > 0.0;
        if ok {
            Ok(())
        } else {
            Err(WorldError::BadConfig(format!("pressure model {self:?}")))
        }
    }

    /// The contact region of the simple polygon `footprint` pushed along `push_dir`.
    pub fn region(&self, footprint: &[Vec2], push_dir: Vec2) -> Result<ContactRegion, WorldError> {
        let uniform = ContactRegion::polygon(footprint, 1.0)?;
        if self.is_uniform() {
            return Ok(uniform);
        }
        let centre = uniform.centre_of_pressure();
        let area = uniform.load();
        let mut gradient = self.gradient_per_mm;
        if self.pusher_height_mm > 0.0 {
            let d = push_dir.try_normalize(0.0).unwrap_or_else(Vec2::zeros);
            let inertia = (d.transpose() * uniform.central_second_moment() * d)[(0, 0)];
            if inertia > 0.0 {
                gradient += d * (self.support_mu * area * self.pusher_height_mm / inertia);
            }
        }
        let (lo, hi) = bounds(footprint);
        let pitch = self.grid_pitch_mm;
        let cols = ((hi.x - lo.x) / pitch).ceil().max(1.0) as usize;
        let rows = ((hi.y - lo.y) / pitch).ceil().max(1.0) as usize;
        let grid = PressureGrid::from_fn(rows, cols, pitch, lo, |r, c| {
            let mid = lo + Vec2::new(c as f64 + 0.5, r as f64 + 0.5) * pitch;
            let relative = (1.0 + gradient.dot(&(mid - centre))).max(0.0);
            relative * covered_fraction(footprint, lo, pitch, r, c)
        })?;
        Ok(ContactRegion::grid(grid)?)
    }
}

fn bounds(points: &[Vec2]) -> (Vec2, Vec2) {
    points.iter().fold(
        (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}
