//! Poses of an object in the plane, and angle wrapping.

use super::{Vec2, rotation};

/// The pose of an object: the position of its frame's origin and its orientation (rad),
/// in the workspace frame (the pad frame for the in-grasp peg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub position: Vec2,
    pub angle: f64,
}

impl Pose {
    pub fn new(x: f64, y: f64, angle: f64) -> Self {
        Self {
            position: Vec2::new(x, y),
            angle,
        }
    }

    /// A point given in the object's frame, in the workspace frame.
    pub fn to_world(&self, local: Vec2) -> Vec2 {
        self.position + rotation(self.angle) * local
    }

    /// A direction given in the object's frame, in the workspace frame.
    pub fn direction_to_world(&self, local: Vec2) -> Vec2 {
        rotation(self.angle) * local
    }

    /// The pose after turning the object by `sweep` (rad, counter-clockwise) about the
    /// workspace point `centre`.
    pub fn rotated_about(&self, centre: Vec2, sweep: f64) -> Pose {
        Pose {
            position: centre + rotation(sweep) * (self.position - centre),
            angle: self.angle + sweep,
        }
    }

    /// The pose after translating by `offset`.
    pub fn translated(&self, offset: Vec2) -> Pose {
        Pose {
            position: self.position + offset,
            angle: self.angle,
        }
    }

    /// Position error (length) and orientation error (rad, wrapped to (−π, π]) to `other`.
    pub fn error_to(&self, other: &Pose) -> (f64, f64) {
        (
            (self.position - other.position).norm(),
            wrap_angle(other.angle - self.angle),
        )
    }
}

/// `angle` wrapped to (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let a = angle.rem_euclid(tau);
    if a > std::f64::consts::PI { a - tau } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_about_a_point_keeps_it_fixed() {
        let pose = Pose::new(1.0, 2.0, 0.3);
        let c = Vec2::new(4.0, -1.0);
        let local = pose.direction_to_world(Vec2::new(1.0, 0.0));
        let turned = pose.rotated_about(c, 0.7);
        assert!((turned.angle - 1.0).abs() < 1e-15);
        // A point of the object at c stays at c.
        let c_local = rotation(-pose.angle) * (c - pose.position);
        assert!((turned.to_world(c_local) - c).norm() < 1e-12);
        assert!(
            (turned.direction_to_world(Vec2::new(1.0, 0.0)) - rotation(0.7) * local).norm() < 1e-12
        );
    }

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        let pi = std::f64::consts::PI;
        assert!((wrap_angle(3.0 * pi) - pi).abs() < 1e-12);
        assert!((wrap_angle(-pi) - pi).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-15);
    }
}
