//! The push geometry of a pushed object: where it is pushed and how it answers, under the
//! straight-line approximation of the rotation-centre locus (thesis §2.3, Fig. 2.7).

use crate::geometry::{Vec2, perp, unit};

/// Where the object is pushed and how it answers, in the object's frame: the contact
/// point, the pure translation line (contact → centre of pressure, distance b) and the
/// straight-line approximation of the rotation-centre locus, the line perpendicular to
/// it at distance δ from the contact (thesis §2.3, Fig. 2.7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushGeometry {
    /// The contact point (object frame).
    pub contact: Vec2,
    /// The direction of the pure translation line (object frame, rad).
    pub ptl_angle: f64,
    /// b: contact to centre of pressure.
    pub cop_distance: f64,
    /// δ: contact to the locus line.
    pub delta: f64,
}

impl PushGeometry {
    /// Unit vector along the pure translation line, object frame.
    pub fn ptl(&self) -> Vec2 {
        unit(self.ptl_angle)
    }

    /// Unit vector along the locus line (the thesis frame's +y), object frame.
    pub fn locus_direction(&self) -> Vec2 {
        perp(self.ptl())
    }

    /// The locus centre: where the locus line crosses the pure translation line.
    pub fn locus_centre(&self) -> Vec2 {
        self.contact + self.ptl() * self.delta
    }

    /// The centre of pressure.
    pub fn centre_of_pressure(&self) -> Vec2 {
        self.contact + self.ptl() * self.cop_distance
    }

    /// The pushing angle θ (rad, from the pure translation line) that turns the object
    /// about the locus point at signed offset `s` along the locus line: the centre at
    /// (δ, s) in the thesis frame lies on the perpendicular to the push, so
    /// tan θ = −δ/s (eq. 2.20's R = δ/sin θ). `s = 0` needs a push across the line:
    /// ±90°, with the sign of the turn.
    pub fn pushing_angle_for_offset(&self, s: f64, sweep: f64) -> f64 {
        if s == 0.0 {
            -sweep.signum() * std::f64::consts::FRAC_PI_2
        } else {
            -(self.delta / s).atan()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushing_angle_matches_the_straight_line_locus() {
        let g = PushGeometry {
            contact: Vec2::zeros(),
            ptl_angle: 0.0,
            cop_distance: 35.0,
            delta: 41.0,
        };
        // A centre δ/tan 20° below the line needs θ = +20°.
        let s = -41.0 / 20f64.to_radians().tan();
        assert!((g.pushing_angle_for_offset(s, -0.1) - 20f64.to_radians()).abs() < 1e-12);
    }
}
