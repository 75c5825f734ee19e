//! Image moments and the principal-axis angle (appendix 2.4, after Driels 1986).
//!
//! With each contact taxel an element of area dA = p² at its centre (x, y), weighted by
//! its raw level w when the frame carries raw levels (else w = 1):
//!
//! - area A = Σ dA over contact taxels, mass M = Σ w dA, centroid (x_c, y_c) = Σ w (x, y) dA / M;
//! - I_x = Σ w (x − x_c)² dA, I_y = Σ w (y − y_c)² dA, I_xy = Σ w (x − x_c)(y − y_c) dA,
//!   each plus the element's own moment w p⁴/12 on the diagonal, so that a digitised
//!   rectangle of width W has I/M → W²/12 across it;
//! - the principal-axis angle θ_p = ½ atan2(2 I_xy, I_x − I_y): the direction of the
//!   major axis (largest spread, the peg's axis) from the x axis.
//!
//! Appendix 2.4 prints tan 2θ_p = −2 I_xy / (I_x − I_y) with I_x = Σ (x − x_c)² A. With
//! those definitions the minus sign gives the mirror image of the axis (−θ for a peg at θ):
//! the minus belongs to the mechanics convention I_x = Σ (y − y_c)² dA. The text also
//! multiplies by the total area A where the element area dA is meant, and a bare
//! tan 2θ_p cannot tell the major axis from the minor one; `atan2` resolves the quadrant.
//! See `docs/thesis-errata.md` and the test below.

use crate::geometry::Vec2;

use super::image::{ContactImage, PAD_PITCH_MM, PAD_TAXELS, set_taxels, taxel_centre};

/// The moments of a contact image, in the pad frame (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageMoments {
    /// Contact taxels.
    pub taxels: usize,
    /// Contact area (mm²).
    pub area: f64,
    /// Σ w dA (mm² times the level unit; equal to `area` on a bit image).
    pub mass: f64,
    /// Centroid, weighted by the raw level when there is one (mm).
    pub centroid: Vec2,
    /// Σ w (x − x_c)² dA.
    pub ix: f64,
    /// Σ w (y − y_c)² dA.
    pub iy: f64,
    /// Σ w (x − x_c)(y − y_c) dA.
    pub ixy: f64,
}

impl ImageMoments {
    /// The principal-axis angle θ_p of the major axis from the x axis, in (−π/2, π/2].
    pub fn axis_angle(&self) -> f64 {
        0.5 * (2.0 * self.ixy).atan2(self.ix - self.iy)
    }

    /// The principal variances (mm²), major first: eigenvalues of the covariance.
    pub fn principal_variances(&self) -> (f64, f64) {
        let (a, b, c) = (
            self.ix / self.mass,
            self.iy / self.mass,
            self.ixy / self.mass,
        );
        let mean = 0.5 * (a + b);
        let half_gap = (0.25 * (a - b).powi(2) + c * c).sqrt();
        (mean + half_gap, (mean - half_gap).max(0.0))
    }

    /// Eccentricity √(1 − λ_minor/λ_major) of the equivalent ellipse: 0 for a disc or a
    /// square, → 1 for a long thin patch.
    pub fn eccentricity(&self) -> f64 {
        let (major, minor) = self.principal_variances();
        if major > 0.0 {
            (1.0 - minor / major).max(0.0).sqrt()
        } else {
            0.0
        }
    }

    /// Width and length (mm) of the rectangle with the same principal variances
    /// (W²/12 and L²/12).
    pub fn equivalent_rectangle(&self) -> (f64, f64) {
        let (major, minor) = self.principal_variances();
        ((12.0 * minor).sqrt(), (12.0 * major).sqrt())
    }
}

/// The moments of the contact taxels, weighted by raw level when present; `None` when no
/// taxel is in contact (or all carry zero weight).
pub fn image_moments(image: &ContactImage) -> Option<ImageMoments> {
    let da = PAD_PITCH_MM * PAD_PITCH_MM;
    let weight = |k: usize| image.raw().map_or(1.0, |raw| f64::from(raw[k]));
    let (mut taxels, mut mass, mut sx, mut sy) = (0usize, 0.0, 0.0, 0.0);
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    let rows = image.row_masks();
    for (r, c) in set_taxels(&rows) {
        let p = taxel_centre(r, c);
        let w = weight(r * PAD_TAXELS + c) * da;
        taxels += 1;
        mass += w;
        sx += w * p.x;
        sy += w * p.y;
        sxx += w * p.x * p.x;
        syy += w * p.y * p.y;
        sxy += w * p.x * p.y;
    }
    if taxels == 0 || mass <= 0.0 {
        return None;
    }
    let centroid = Vec2::new(sx / mass, sy / mass);
    let own = mass * PAD_PITCH_MM * PAD_PITCH_MM / 12.0;
    Some(ImageMoments {
        taxels,
        area: taxels as f64 * da,
        mass,
        centroid,
        ix: sxx - mass * centroid.x * centroid.x + own,
        iy: syy - mass * centroid.y * centroid.y + own,
        ixy: sxy - mass * centroid.x * centroid.y,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::image::TAXEL_COUNT;

    /// A digital line of taxels at `slope` (rows per column) through row 10.
    fn diagonal_band(slope: f64) -> ContactImage {
        ContactImage::from_fn(|r, c| {
            let centre = 10.0 + slope * c as f64;
            (r as f64 - centre).abs() <= 1.0
        })
    }

    #[test]
    fn rectangle_moments_match_the_closed_form() {
        // A 10 × 4 taxel block: I_x = M (10p)²/12 exactly with the element term.
        let img = ContactImage::from_fn(|r, c| (5..9).contains(&r) && (3..13).contains(&c));
        let m = image_moments(&img).unwrap();
        let p = PAD_PITCH_MM;
        assert_eq!(m.taxels, 40);
        assert!((m.centroid - Vec2::new(8.0 * p, 7.0 * p)).norm() < 1e-12);
        assert!((m.ix / m.mass - (10.0 * p).powi(2) / 12.0).abs() < 1e-9);
        assert!((m.iy / m.mass - (4.0 * p).powi(2) / 12.0).abs() < 1e-9);
        assert!(m.ixy.abs() < 1e-9);
        let (w, l) = m.equivalent_rectangle();
        assert!((w - 4.0 * p).abs() < 1e-9 && (l - 10.0 * p).abs() < 1e-9);
        assert!(m.axis_angle().abs() < 1e-12);
    }

    #[test]
    fn atan2_resolves_the_quadrant_and_the_printed_sign_mirrors() {
        // A band at +45° in the pad frame (y grows with x).
        let m = image_moments(&diagonal_band(1.0)).unwrap();
        assert!((m.axis_angle() - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
        // A steep band (≈ 63°): a bare arctan of the printed ratio lands in (−45°, 45°).
        let steep = image_moments(&diagonal_band(2.0)).unwrap();
        let theta = steep.axis_angle();
        assert!((theta - 2f64.atan()).abs() < 0.05, "{theta}");
        let printed = 0.5 * (-2.0 * steep.ixy / (steep.ix - steep.iy)).atan();
        assert!(printed.abs() < std::f64::consts::FRAC_PI_4);
        assert!((printed + (theta - std::f64::consts::FRAC_PI_2)).abs() < 1e-9);
        // On the shallow band, the printed formula gives the mirror angle −θ.
        let shallow = image_moments(&diagonal_band(0.5)).unwrap();
        let printed = 0.5 * (-2.0 * shallow.ixy / (shallow.ix - shallow.iy)).atan();
        assert!((printed + shallow.axis_angle()).abs() < 1e-12);
    }

    #[test]
    fn raw_levels_weight_the_centroid_and_empty_has_none() {
        let mut levels = vec![0u8; TAXEL_COUNT];
        levels[2 * 44 + 2] = 30;
        levels[2 * 44 + 3] = 10;
        let m = image_moments(&ContactImage::from_raw(levels, 1).unwrap()).unwrap();
        let x = (30.0 * 2.5 + 10.0 * 3.5) / 40.0 * PAD_PITCH_MM;
        assert!((m.centroid.x - x).abs() < 1e-12);
        assert!(image_moments(&ContactImage::from_fn(|_, _| false)).is_none());
    }
}
