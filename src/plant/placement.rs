//! Where the object is in the plane: the contact point, the direction of the pure
//! translation line, and the object's outline placed there.

use std::f64::consts::{FRAC_PI_2, SQRT_2};

use super::{Path, PlantError, PlantState};

/// Where the pushed object is, as the plant models place it: the contact point (mm) and the
/// world angle (rad) of the pure translation line from the contact towards the centre of
/// pressure. (Not a pose of the object's frame: that is [`crate::geometry::Pose`].)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactHeading {
    pub contact: [f64; 2],
    pub heading: f64,
}

/// The pose for the simulated state on `path`.
///
/// Line (Fig. 2.7): the contact is at (s, d) and the pure translation line makes the angle
/// φ with the x axis. Arc (Fig. 2.10): the contact is at polar angle ψ = s and radius ρ + d
/// about the centre; the clockwise tangent there points at ψ − π/2, and the pure
/// translation line is φ from it (as `curvesim.c` places the box).
pub fn pose_of(path: &Path, state: &PlantState) -> ContactHeading {
    match *path {
        Path::Line => ContactHeading {
            contact: [state.s, state.d],
            heading: state.phi,
        },
        Path::Arc { rho, centre } => {
            let r = rho + state.d;
            ContactHeading {
                contact: [centre[0] + r * state.s.cos(), centre[1] + r * state.s.sin()],
                heading: state.s - FRAC_PI_2 + state.phi,
            }
        }
    }
}

/// A closed polygon in the object's own frame: origin at the contact point, x axis along
/// the pure translation line (towards the centre of pressure), millimetres.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    vertices: Vec<[f64; 2]>,
}

impl Outline {
    /// An outline from its vertices, in order; at least three, all finite.
    pub fn new(vertices: Vec<[f64; 2]>) -> Result<Self, PlantError> {
        let finite = vertices
            .iter()
            .all(|v| v[0].is_finite() && v[1].is_finite());
        if vertices.len() < 3 || !finite {
            return Err(PlantError::BadOutline(vertices.len()));
        }
        Ok(Self { vertices })
    }

    /// The square of Figs. 4.3 and 6.4, of side `side` (mm), pushed at a corner, so that the
    /// pure translation line is its diagonal.
    pub fn square_pushed_at_corner(side: f64) -> Result<Self, PlantError> {
        if !(side.is_finite() && side > 0.0) {
            return Err(PlantError::BadSide(side));
        }
        let half = side / SQRT_2;
        Self::new(vec![
            [0.0, 0.0],
            [half, -half],
            [side * SQRT_2, 0.0],
            [half, half],
        ])
    }

    /// The vertices in the object frame.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The vertices placed at `pose` in the plane.
    pub fn placed(&self, pose: &ContactHeading) -> Vec<[f64; 2]> {
        self.vertices.iter().map(|v| place(v, pose)).collect()
    }

    /// The area centroid (object frame), or the vertex mean for a degenerate polygon.
    pub fn centroid(&self) -> [f64; 2] {
        let n = self.vertices.len();
        let (mut area2, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let [x0, y0] = self.vertices[i];
            let [x1, y1] = self.vertices[(i + 1) % n];
            let cross = x0 * y1 - x1 * y0;
            area2 += cross;
            cx += (x0 + x1) * cross;
            cy += (y0 + y1) * cross;
        }
        if area2.abs() < f64::EPSILON {
            let sum = self
                .vertices
                .iter()
                .fold([0.0, 0.0], |s, v| [s[0] + v[0], s[1] + v[1]]);
            return [sum[0] / n as f64, sum[1] / n as f64];
        }
        [cx / (3.0 * area2), cy / (3.0 * area2)]
    }

    /// The centroid placed at `pose` in the plane.
    pub fn placed_centroid(&self, pose: &ContactHeading) -> [f64; 2] {
        place(&self.centroid(), pose)
    }
}

fn place(v: &[f64; 2], pose: &ContactHeading) -> [f64; 2] {
    let (sin, cos) = pose.heading.sin_cos();
    [
        pose.contact[0] + cos * v[0] - sin * v[1],
        pose.contact[1] + sin * v[0] + cos * v[1],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_is_placed_rigidly() {
        let square = Outline::square_pushed_at_corner(50.0).unwrap();
        let centroid = square.centroid();
        assert!((centroid[0] - 25.0 * SQRT_2).abs() < 1e-12 && centroid[1].abs() < 1e-12);
        let pose = ContactHeading {
            contact: [3.0, 4.0],
            heading: 0.7,
        };
        let placed = square.placed(&pose);
        for i in 0..4 {
            let a = placed[i];
            let b = placed[(i + 1) % 4];
            let side = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
            assert!((side - 50.0).abs() < 1e-12);
        }
        assert_eq!(placed[0], [3.0, 4.0]);
        let c = square.placed_centroid(&pose);
        assert!((c[1] - 4.0 - 25.0 * SQRT_2 * 0.7f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn arc_pose_sits_on_the_circle_with_tangent_heading() {
        let path = Path::Arc {
            rho: 100.0,
            centre: [1.0, 2.0],
        };
        let state = PlantState {
            phi: 0.0,
            d: 0.0,
            h: 0.0,
            s: FRAC_PI_2,
        };
        let pose = pose_of(&path, &state);
        assert!((pose.contact[0] - 1.0).abs() < 1e-12 && (pose.contact[1] - 102.0).abs() < 1e-12);
        // At the top of a clockwise circle the motion is towards +x.
        assert!(pose.heading.abs() < 1e-15);
    }

    #[test]
    fn refuses_bad_outlines() {
        assert_eq!(
            Outline::square_pushed_at_corner(0.0),
            Err(PlantError::BadSide(0.0))
        );
        assert_eq!(
            Outline::new(vec![[0.0, 0.0], [1.0, 0.0]]),
            Err(PlantError::BadOutline(2))
        );
        assert!(Outline::new(vec![[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]).is_err());
    }
}
