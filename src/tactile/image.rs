//! The contact image: one frame of the 44×44 tactile array after thresholding.
//!
//! Taxel (r, c) is element `r·44 + c` (row-major, row 0 first) and its centre lies at
//! ((c + ½)·p, (r + ½)·p) in the pad frame S, p = 1.27 mm (ARCHITECTURE.md). A frame from
//! a comparator-only device carries bits only; a frame from a device with an A/D converter
//! also carries the raw 8-bit levels, which the moments use as weights (appendix 2.2).

use std::sync::Arc;

use crate::geometry::Vec2;
pub use crate::geometry::pad::{PAD_PITCH_MM, PAD_TAXELS};

/// Number of taxels in a frame.
pub const TAXEL_COUNT: usize = PAD_TAXELS * PAD_TAXELS;

/// The mask of a full row: bits 0 … 43.
pub const ROW_MASK: u64 = (1 << PAD_TAXELS) - 1;
/// Side of the pad (mm).
pub const PAD_SIZE_MM: f64 = PAD_TAXELS as f64 * PAD_PITCH_MM;

/// Why a contact image could not be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ImageError {
    #[error("a contact image has {expected} taxels (44×44), got {got}")]
    WrongLength { expected: usize, got: usize },
    #[error("a contact image is 44×44 taxels, got {width}×{height}")]
    WrongSize { width: usize, height: usize },
}

/// One thresholded frame: which taxels are in contact, and the raw levels if known.
///
/// The bits are held as one 44-bit mask per row (bit c of row r is taxel (r, c)): every
/// stage of the pose (cleanup, edge mask, band searches, moments) works on 44 taxels at a
/// time, so the masks are the representation, not a view built per stage. The raw levels
/// are shared (`Arc`): the cleaned image the stages pass along keeps them without a copy.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ContactImage {
    rows: [u64; PAD_TAXELS],
    raw: Option<Arc<[u8]>>,
}

impl ContactImage {
    /// A bit image from row-major contact flags.
    pub fn from_bits(bits: Vec<bool>) -> Result<Self, ImageError> {
        check_length(bits.len())?;
        Ok(Self {
            rows: rows_from_fn(|r, c| bits[r * PAD_TAXELS + c]),
            raw: None,
        })
    }

    /// A raw image: `levels` row-major, a taxel in contact when its level is at least
    /// `threshold` (a level of 0 is never contact).
    pub fn from_raw(levels: Vec<u8>, threshold: u8) -> Result<Self, ImageError> {
        check_length(levels.len())?;
        let threshold = threshold.max(1);
        Ok(Self {
            rows: rows_from_fn(|r, c| levels[r * PAD_TAXELS + c] >= threshold),
            raw: Some(levels.into()),
        })
    }

    /// A bit image with taxel (r, c) in contact when `contact(r, c)`.
    pub fn from_fn(contact: impl FnMut(usize, usize) -> bool) -> Self {
        Self {
            rows: rows_from_fn(contact),
            raw: None,
        }
    }

    /// Whether taxel (r, c) is in contact; false outside the pad.
    #[inline]
    pub fn is_contact(&self, r: isize, c: isize) -> bool {
        inside_pad(r, c) && self.rows[r as usize] >> c & 1 == 1
    }

    /// The bits as one 44-bit mask per row (bit c is column c): the form the cleanup,
    /// the edge mask and the band searches work on, 44 taxels at a time.
    #[inline]
    pub fn row_masks(&self) -> [u64; PAD_TAXELS] {
        self.rows
    }

    /// The same frame (raw levels kept) with the bits of `rows` (one mask per row).
    pub(crate) fn with_row_masks(&self, rows: &[u64; PAD_TAXELS]) -> Self {
        Self {
            rows: rows.map(|m| m & ROW_MASK),
            raw: self.raw.clone(),
        }
    }

    /// The row-major contact flags.
    pub fn bits(&self) -> Vec<bool> {
        (0..TAXEL_COUNT)
            .map(|k| self.rows[k / PAD_TAXELS] >> (k % PAD_TAXELS) & 1 == 1)
            .collect()
    }

    /// The row-major raw levels, if the device reported them.
    pub fn raw(&self) -> Option<&[u8]> {
        self.raw.as_deref()
    }

    /// Number of taxels in contact.
    pub fn contact_count(&self) -> usize {
        self.rows.iter().map(|m| m.count_ones() as usize).sum()
    }

    /// Whether any contact taxel lies on the pad's outer row or column: then the contact
    /// region is probably clipped by the pad border.
    pub fn touches_border(&self) -> bool {
        let edge_columns = 1 | 1 << (PAD_TAXELS - 1);
        self.rows[0] != 0
            || self.rows[PAD_TAXELS - 1] != 0
            || self.rows.iter().any(|m| m & edge_columns != 0)
    }
}

/// Row masks with bit c of row r set when `contact(r, c)`.
fn rows_from_fn(mut contact: impl FnMut(usize, usize) -> bool) -> [u64; PAD_TAXELS] {
    std::array::from_fn(|r| (0..PAD_TAXELS).fold(0, |m, c| m | u64::from(contact(r, c)) << c))
}

/// The radius of the [`boundary_band`] that holds every taxel within `distance` (mm) of
/// a footprint boundary lying within half a pitch of the patch's. A taxel at distance d
/// from a straight edge has a taxel across it within ⌈d/p⌉ steps (one step moves the
/// centre by at least a pitch across an axis-aligned edge, √2 pitches across a diagonal
/// one), and d is at most `distance` + p/2.
pub fn band_radius(distance: f64) -> usize {
    (distance / PAD_PITCH_MM + 0.5).ceil().max(1.0) as usize
}

/// The taxels within `radius` taxels (Chebyshev distance) of both an on and an off
/// taxel of `rows`: a band about the patch's boundary, `2·radius` taxels wide. The fits
/// evaluate only these (a few hundred taxels, not 1936); a footprint boundary within a
/// pitch or two of the patch's lies inside the band.
pub fn boundary_band(rows: &[u64; PAD_TAXELS], radius: usize) -> [u64; PAD_TAXELS] {
    let off = rows.map(|m| !m & ROW_MASK);
    let (near_on, near_off) = (dilate(rows, radius), dilate(&off, radius));
    std::array::from_fn(|r| near_on[r] & near_off[r])
}

/// Chebyshev dilation of row masks by `radius` taxels (off the pad stays empty).
pub fn dilate(rows: &[u64; PAD_TAXELS], radius: usize) -> [u64; PAD_TAXELS] {
    let across: [u64; PAD_TAXELS] =
        rows.map(|m| (1..=radius).fold(m, |acc, k| acc | m << k | m >> k) & ROW_MASK);
    std::array::from_fn(|r| {
        let (lo, hi) = (r.saturating_sub(radius), (r + radius).min(PAD_TAXELS - 1));
        across[lo..=hi].iter().fold(0, |acc, m| acc | m)
    })
}

/// The (row, column) of every set bit of `rows`, in raster order.
pub fn set_taxels(rows: &[u64; PAD_TAXELS]) -> impl Iterator<Item = (usize, usize)> + '_ {
    rows.iter().enumerate().flat_map(|(r, &m)| {
        std::iter::successors((m != 0).then_some(m), |&rest| {
            let next = rest & (rest - 1);
            (next != 0).then_some(next)
        })
        .map(move |rest| (r, rest.trailing_zeros() as usize))
    })
}

/// Whether (r, c) indexes a taxel of the pad.
#[inline]
pub fn inside_pad(r: isize, c: isize) -> bool {
    (0..PAD_TAXELS as isize).contains(&r) && (0..PAD_TAXELS as isize).contains(&c)
}

/// The centre of taxel (r, c) in the pad frame S (mm).
#[inline]
pub fn taxel_centre(r: usize, c: usize) -> Vec2 {
    Vec2::new(
        (c as f64 + 0.5) * PAD_PITCH_MM,
        (r as f64 + 0.5) * PAD_PITCH_MM,
    )
}

/// The centre of the pad (mm).
pub fn pad_centre() -> Vec2 {
    Vec2::new(0.5 * PAD_SIZE_MM, 0.5 * PAD_SIZE_MM)
}

fn check_length(got: usize) -> Result<(), ImageError> {
    if got == TAXEL_COUNT {
        Ok(())
    } else {
        Err(ImageError::WrongLength {
            expected: TAXEL_COUNT,
            got,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taxel_centres_follow_the_pad_frame() {
        assert_eq!(taxel_centre(0, 0), Vec2::new(0.635, 0.635));
        let c = taxel_centre(2, 5);
        assert!((c.x - 5.5 * 1.27).abs() < 1e-12 && (c.y - 2.5 * 1.27).abs() < 1e-12);
        assert!((PAD_SIZE_MM - 55.88).abs() < 1e-12);
    }

    #[test]
    fn wrong_lengths_are_refused_and_raw_thresholds() {
        assert!(ContactImage::from_bits(vec![false; 10]).is_err());
        assert!(ContactImage::from_raw(vec![0; 1937], 5).is_err());
        let mut levels = vec![0u8; TAXEL_COUNT];
        levels[45] = 9;
        levels[46] = 4;
        let img = ContactImage::from_raw(levels, 5).unwrap();
        assert!(img.is_contact(1, 1) && !img.is_contact(1, 2));
        assert_eq!(img.contact_count(), 1);
        assert!(!img.touches_border());
        assert!(!img.is_contact(-1, 0) && !img.is_contact(0, 44));
    }
}
