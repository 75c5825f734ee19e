//! The centre-difference edge mask of appendix 2.4.
//!
//! At each taxel the contact function b (1 in contact, 0 not) is differentiated with the
//! centre difference g_x = (b(r, c+1) − b(r, c−1)) / 2p, g_y = (b(r+1, c) − b(r−1, c)) / 2p,
//! the second-order accurate approximation of the first derivative the appendix names.
//! A taxel with a non-zero gradient is an edge point; the gradient points into the
//! contact region. Because the difference is centred, both the taxel just inside and the
//! taxel just outside a boundary are marked, so the midline of the marked band is the
//! boundary itself.
//!
//! The pad border is not an edge of the contact: outside the pad the function is
//! extended by replication (a one-sided difference there), so a patch clipped by the
//! border gets no spurious edge along it.

use crate::geometry::Vec2;

use super::image::{ContactImage, PAD_PITCH_MM, PAD_TAXELS, ROW_MASK, taxel_centre};

/// A taxel on the boundary of the contact region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgePoint {
    /// The taxel's centre (mm).
    pub position: Vec2,
    /// The centre-difference gradient of the contact function (1/mm), pointing inwards.
    pub gradient: Vec2,
}

/// Every taxel where the centre-difference gradient of the contact function is non-zero,
/// in raster order. Computed on row masks: with the border replicated, the left
/// neighbour of column c is bit c of `m << 1` (and column 0 its own), so the taxels with
/// g_x ≠ 0 are `left ^ right` and those with g_y ≠ 0 `up ^ down`, 44 at a time.
pub fn centre_difference_edges(image: &ContactImage) -> Vec<EdgePoint> {
    let rows = image.row_masks();
    let last = PAD_TAXELS - 1;
    let scale = 1.0 / (2.0 * PAD_PITCH_MM);
    let mut points = Vec::with_capacity(256);
    for r in 0..PAD_TAXELS {
        let mid = rows[r];
        let left = (mid << 1 | mid & 1) & ROW_MASK;
        let right = mid >> 1 | mid & 1 << last;
        let up = if r > 0 { rows[r - 1] } else { mid };
        let down = if r < last { rows[r + 1] } else { mid };
        let mut marked = (left ^ right) | (up ^ down);
        while marked != 0 {
            let c = marked.trailing_zeros() as usize;
            marked &= marked - 1;
            let bit = |m: u64| f64::from((m >> c & 1) as u8);
            points.push(EdgePoint {
                position: taxel_centre(r, c),
                gradient: Vec2::new(bit(right) - bit(left), bit(down) - bit(up)) * scale,
            });
        }
    }
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The centre difference taxel by taxel, the border replicated.
    fn naive_edges(image: &ContactImage) -> Vec<EdgePoint> {
        let b = |r: isize, c: isize, r0: isize, c0: isize| {
            let (r, c) = if crate::tactile::image::inside_pad(r, c) {
                (r, c)
            } else {
                (r0, c0)
            };
            f64::from(u8::from(image.is_contact(r, c)))
        };
        let n = PAD_TAXELS as isize;
        let mut points = Vec::new();
        for r in 0..n {
            for c in 0..n {
                let gx = b(r, c + 1, r, c) - b(r, c - 1, r, c);
                let gy = b(r + 1, c, r, c) - b(r - 1, c, r, c);
                if gx != 0.0 || gy != 0.0 {
                    points.push(EdgePoint {
                        position: taxel_centre(r as usize, c as usize),
                        gradient: Vec2::new(gx, gy) / (2.0 * PAD_PITCH_MM),
                    });
                }
            }
        }
        points
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(128))]
        #[test]
        fn row_masks_agree_with_the_naive_centre_difference(
            bits in proptest::collection::vec(proptest::prelude::any::<bool>(), PAD_TAXELS * PAD_TAXELS),
        ) {
            let image = ContactImage::from_bits(bits).unwrap();
            proptest::prop_assert_eq!(centre_difference_edges(&image), naive_edges(&image));
        }
    }

    #[test]
    fn block_edges_are_two_taxels_deep_and_point_inwards() {
        // Rows 10..20, all columns: clipped left and right by the pad border.
        let img = ContactImage::from_fn(|r, _| (10..20).contains(&r));
        let edges = centre_difference_edges(&img);
        assert_eq!(edges.len(), 4 * PAD_TAXELS, "rows 9, 10, 19 and 20");
        for e in &edges {
            assert_eq!(e.gradient.x, 0.0, "no edge along the pad border");
            let row = (e.position.y / PAD_PITCH_MM - 0.5).round();
            assert!([9.0, 10.0, 19.0, 20.0].contains(&row));
            let inward = if row < 15.0 { 1.0 } else { -1.0 };
            assert!(e.gradient.y * inward > 0.0);
        }
    }
}
