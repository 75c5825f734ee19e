//! Isolated flips at the patch's boundary: taxels that no footprint of a peg samples the
//! way the frame shows them, found from their 4-neighbours alone.
//!
//! The cleanup ([`super::cleanup`]) removes the flips away from the patch; a flip beside
//! it (an on taxel just outside a side, an off taxel just inside) survives, and then no
//! footprint reproduces the frame. Two facts about a frame that samples a convex
//! footprint at the taxel centres (half-coverage thresholding along a straight edge,
//! [`super::strip_fit`]) single such flips out:
//!
//! - an off taxel between two on taxels (left and right, or above and below) is a flip:
//!   its centre is the midpoint of two centres inside a convex set, so inside;
//! - an on taxel with at most one on 4-neighbour, away from the pad's outer ring, is a
//!   flip along a side of a strip wider than two pitches: moving from a centre inside
//!   the strip by a pitch along each axis towards the strip's middle stays inside
//!   (a distance of at most one pitch, less than half the width), so a taxel on a side
//!   has at least two on 4-neighbours. Near the peg's ends (corners) this is not so (a
//!   corner taxel often has one), so on taxels within [`END_CLEARANCE`] of a visible
//!   end of the given footprint are left as they are.
//!
//! The pose uses the repaired frame only when some footprint reproduces all of it, so a
//! taxel wrongly repaired shows as an empty preimage and the model fit runs instead.

use super::footprint::Footprint;
use super::image::{ContactImage, PAD_PITCH_MM, PAD_TAXELS, taxel_centre};

/// On taxels closer than this (mm) along the axis to a visible end are not flips:
/// two and a half pitches, the reach of a corner's staircase at the peg's widths.
pub const END_CLEARANCE: f64 = 2.5 * PAD_PITCH_MM;

/// The 44 columns of a row mask.
const ROW: u64 = (1 << PAD_TAXELS) - 1;
/// The columns of a row mask off the pad's outer columns.
const INNER_COLUMNS: u64 = ROW & !(1 | 1 << (PAD_TAXELS - 1));

/// The frame with its isolated boundary flips undone, and how many there were; `None`
/// when there are none. `footprint` (its axis and visible ends, roughly) says where the
/// corners are.
pub fn repair_boundary_flips(
    image: &ContactImage,
    footprint: &Footprint,
) -> Option<(ContactImage, usize)> {
    let frame = footprint.axis_frame();
    let near_end = |r: usize, c: usize| {
        let (t, _) = frame.coordinates(taxel_centre(r, c));
        footprint.lo.is_some_and(|lo| t < lo + END_CLEARANCE)
            || footprint.hi.is_some_and(|hi| t > hi - END_CLEARANCE)
    };
    let rows = image.row_masks();
    let last = PAD_TAXELS - 1;
    let mut repaired = rows;
    let mut flips = 0;
    for r in 0..PAD_TAXELS {
        let mid = rows[r];
        let up = if r > 0 { rows[r - 1] } else { 0 };
        let down = if r < last { rows[r + 1] } else { 0 };
        // Bit c of `left` is taxel (r, c − 1), of `right` taxel (r, c + 1).
        let (left, right) = ((mid << 1) & ROW, mid >> 1);
        let between = (left & right) | (up & down);
        let filled = !mid & between & ROW;
        let two_or_more = (left & (right | up | down)) | (right & (up | down)) | (up & down);
        let inner = if r > 0 && r < last { INNER_COLUMNS } else { 0 };
        let mut cleared = mid & !two_or_more & inner;
        let mut candidates = cleared;
        while candidates != 0 {
            let c = candidates.trailing_zeros() as usize;
            candidates &= candidates - 1;
            if near_end(r, c) {
                cleared &= !(1 << c);
            }
        }
        repaired[r] = (mid | filled) & !cleared;
        flips += (filled | cleared).count_ones() as usize;
    }
    (flips > 0).then(|| (image.with_row_masks(&repaired), flips))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4-taxel-wide diagonal band, sampled at the taxel centres.
    fn band() -> ContactImage {
        ContactImage::from_fn(|r, c| (r as f64 - 0.6 * c as f64 - 8.0).abs() < 2.4)
    }

    #[test]
    fn sampled_strips_have_no_flips_and_single_flips_beside_them_are_undone() {
        let no_ends = Footprint {
            axis_angle: 0.0,
            offset: 0.0,
            width: 5.0,
            lo: None,
            hi: None,
        };
        assert_eq!(
            repair_boundary_flips(&band(), &no_ends),
            None,
            "a diagonal strip"
        );
        let strip = |r: usize, c: usize| (18..22).contains(&r) && (2..42).contains(&c);
        let clean = ContactImage::from_fn(strip);
        assert_eq!(
            repair_boundary_flips(&clean, &no_ends),
            None,
            "an axis-aligned strip"
        );
        // An off taxel inside the strip and an on taxel just outside it, far apart.
        let noisy =
            ContactImage::from_fn(|r, c| strip(r, c) ^ ((r, c) == (20, 10) || (r, c) == (17, 30)));
        let (repaired, flips) = repair_boundary_flips(&noisy, &no_ends).expect("two flips");
        assert_eq!((flips, repaired), (2, clean));
        // Beside a visible end an on taxel with one on neighbour is a corner, not a flip.
        let ended = Footprint {
            hi: Some(25.0),
            ..no_ends
        };
        let corner = ContactImage::from_fn(|r, c| strip(r, c) || (r, c) == (17, 41));
        assert_eq!(repair_boundary_flips(&corner, &ended), None);
    }
}
