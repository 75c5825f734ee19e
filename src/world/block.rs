//! The thesis's testbed (§3.2, §6.6): a uniform square block on a felt-covered table,
//! pushed at a corner held in the V-groove flange at the end of the arm's link, whose
//! encoder reads the block's orientation relative to the link.

use super::pressure::PressureModel;
use super::{SlidingBody, WorldError};
use crate::geometry::Pose;
use crate::geometry::{Vec2, unit};
use crate::mechanics::ContactRegion;

/// The block: body frame at its centre, sides along the axes, pushed at the corner
/// (−s/2, −s/2), so the pure translation line runs along the diagonal at 45°.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableBlock {
    pub side_mm: f64,
    pub pressure: PressureModel,
    /// How far ahead of the encoder shaft the pushed corner sits, along the diagonal
    /// (thesis §6.6: "less than a centimeter"); 0 = in line.
    pub flange_offset_mm: f64,
}

impl Default for TableBlock {
    fn default() -> Self {
        Self {
            side_mm: 50.0,
            pressure: PressureModel::default(),
            flange_offset_mm: 0.0,
        }
    }
}

impl TableBlock {
    /// The block's outline at `pose`.
    pub fn outline(&self, pose: &Pose) -> Vec<Vec2> {
        let h = 0.5 * self.side_mm;
        [(-h, -h), (h, -h), (h, h), (-h, h)]
            .iter()
            .map(|&(x, y)| pose.to_world(Vec2::new(x, y)))
            .collect()
    }

    /// What the flange encoder reads for the link at `link_angle`: the angle of the
    /// block's diagonal (its pure translation line) from the link (rad). The flange turns
    /// with the captured corner, so it reads the block's orientation exactly; what the
    /// offset corrupts is where the corner is (ahead of the shaft the arm's kinematics
    /// place), and so the state d and the pushing direction the corner sees.
    pub fn flange_reading(&self, pose: &Pose, link_angle: f64) -> f64 {
        crate::geometry::wrap_angle(pose.angle + std::f64::consts::FRAC_PI_4 - link_angle)
    }
}

impl SlidingBody for TableBlock {
    fn contact_region(&self, pose: &Pose, push_dir: Vec2) -> Result<ContactRegion, WorldError> {
        if !(self.side_mm.is_finite() && self.side_mm > 0.0) {
            return Err(WorldError::BadConfig(format!(
                "block side {}",
                self.side_mm
            )));
        }
        self.pressure.validate()?;
        self.pressure.region(&self.outline(pose), push_dir)
    }

    fn contact_local(&self) -> Vec2 {
        Vec2::repeat(-0.5 * self.side_mm)
    }

    fn push_normal_local(&self) -> Vec2 {
        unit(std::f64::consts::FRAC_PI_4)
    }

    fn contact_offset_local(&self) -> Vec2 {
        unit(std::f64::consts::FRAC_PI_4) * self.flange_offset_mm
    }
}
