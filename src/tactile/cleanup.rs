//! Noise removal before any estimate: isolated taxels removed, pinholes filled, and only
//! the main connected component kept.
//!
//! A thresholded tactile frame has two kinds of noise that bias the moments (appendix 2.4
//! notes how sensitive they are to it) and add spurious Hough votes: isolated flipped
//! taxels, in the background or inside the patch, and small detached blobs. An on taxel
//! with no on 8-neighbour is cleared; an off taxel whose four in-pad 4-neighbours are all
//! on is set; then the largest 4-connected component is kept (union-find over the row
//! runs, on 44-bit row masks: a few runs a row, not 1936 taxels; imageproc's
//! `connected_components` labelled every pixel and took 9 µs of a 20 µs budget).
//! Four-connectivity drops a
//! speck that touches the patch only at a corner; a peg at least one pitch wide is always
//! 4-connected.

use super::image::{ContactImage, PAD_TAXELS, ROW_MASK};

/// What the cleanup did to a frame.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Cleaned {
    /// The cleaned image.
    pub image: ContactImage,
    /// Isolated on taxels cleared.
    pub isolated_removed: usize,
    /// Pinholes (isolated off taxels inside the patch) filled.
    pub pinholes_filled: usize,
    /// On taxels dropped with the components other than the main one.
    pub minor_components_dropped: usize,
}

/// Remove isolated taxels, fill pinholes and keep the main component.
pub fn clean_contact_image(image: &ContactImage) -> Cleaned {
    let (despeckled, isolated_removed, pinholes_filled) = despeckle_rows(&image.row_masks());
    let main = main_component_rows(&despeckled);
    let ones = |rs: &[u64; PAD_TAXELS]| rs.iter().map(|m| m.count_ones() as usize).sum::<usize>();
    let minor_components_dropped = ones(&despeckled) - ones(&main);
    Cleaned {
        image: image.with_row_masks(&main),
        isolated_removed,
        pinholes_filled,
        minor_components_dropped,
    }
}

/// Clear on taxels without an on 8-neighbour and set off taxels whose in-pad 4-neighbours
/// are all on (every taxel of the 44 × 44 pad has at least two). Both rules read the
/// original frame. Returns the image and the two counts.
pub fn remove_isolated_taxels(image: &ContactImage) -> (ContactImage, usize, usize) {
    let (rows, removed, filled) = despeckle_rows(&image.row_masks());
    (image.with_row_masks(&rows), removed, filled)
}

/// [`remove_isolated_taxels`] on row masks (bit c of row r is taxel (r, c)), 44 taxels
/// at a time: the left neighbour of bit c is bit c of `m << 1`, the right one of `m >> 1`.
fn despeckle_rows(rows: &[u64; PAD_TAXELS]) -> ([u64; PAD_TAXELS], usize, usize) {
    let last = PAD_TAXELS - 1;
    let mut out = [0u64; PAD_TAXELS];
    let (mut removed, mut filled) = (0, 0);
    for r in 0..PAD_TAXELS {
        let mid = rows[r];
        let up = if r > 0 { rows[r - 1] } else { 0 };
        let down = if r < last { rows[r + 1] } else { 0 };
        let vertical = up | down;
        let n8 = (vertical | mid << 1 | mid >> 1 | vertical << 1 | vertical >> 1) & ROW_MASK;
        let isolated = mid & !n8;
        // A neighbour off the pad counts as on: only in-pad neighbours must be.
        let left = mid << 1 | 1;
        let right = mid >> 1 | 1 << last;
        let up_on = if r > 0 { up } else { ROW_MASK };
        let down_on = if r < last { down } else { ROW_MASK };
        let pinholes = !mid & left & right & up_on & down_on & ROW_MASK;
        removed += isolated.count_ones() as usize;
        filled += pinholes.count_ones() as usize;
        out[r] = (mid & !isolated) | pinholes;
    }
    (out, removed, filled)
}

/// Keep the largest 4-connected component of on taxels (ties: the one met first in
/// raster order). Returns the image and how many on taxels were dropped.
pub fn keep_main_component(image: &ContactImage) -> (ContactImage, usize) {
    let rows = image.row_masks();
    let main = main_component_rows(&rows);
    let count = |rs: &[u64; PAD_TAXELS]| rs.iter().map(|m| m.count_ones() as usize).sum::<usize>();
    (image.with_row_masks(&main), count(&rows) - count(&main))
}

/// A run of on taxels in one row (its column mask), its union-find parent, and the size
/// of its component while it is a root.
#[derive(Debug, Clone, Copy)]
struct Run {
    row: usize,
    mask: u64,
    parent: usize,
    size: usize,
}

/// The largest 4-connected component, labelled by runs (row segments) with union-find:
/// two runs in adjacent rows are 4-connected exactly when their column masks overlap.
/// A frame has a few runs per row, so this touches each run and each overlapping pair
/// once, not every taxel.
fn main_component_rows(rows: &[u64; PAD_TAXELS]) -> [u64; PAD_TAXELS] {
    let mut runs: Vec<Run> = Vec::with_capacity(128);
    let mut row_start = [0usize; PAD_TAXELS + 1];
    for (r, &m) in rows.iter().enumerate() {
        row_start[r] = runs.len();
        let mut rest = m;
        while rest != 0 {
            let start = rest.trailing_zeros();
            let length = (!(rest >> start)).trailing_zeros();
            let mask = ((1u64 << length) - 1) << start;
            rest &= !mask;
            let index = runs.len();
            runs.push(Run {
                row: r,
                mask,
                parent: index,
                size: length as usize,
            });
        }
    }
    row_start[PAD_TAXELS] = runs.len();
    fn root(runs: &mut [Run], mut i: usize) -> usize {
        while runs[i].parent != i {
            runs[i].parent = runs[runs[i].parent].parent;
            i = runs[i].parent;
        }
        i
    }
    for r in 1..PAD_TAXELS {
        for i in row_start[r]..row_start[r + 1] {
            for j in row_start[r - 1]..row_start[r] {
                if runs[i].mask & runs[j].mask != 0 {
                    let (a, b) = (root(&mut runs, i), root(&mut runs, j));
                    // The root is the earlier run, so ties go to raster order.
                    let (keep, join) = (a.min(b), a.max(b));
                    if keep != join {
                        runs[join].parent = keep;
                        runs[keep].size += runs[join].size;
                    }
                }
            }
        }
    }
    let main = (0..runs.len())
        .filter(|&i| runs[i].parent == i)
        .max_by_key(|&i| (runs[i].size, std::cmp::Reverse(i)));
    let mut out = [0u64; PAD_TAXELS];
    if let Some(main) = main {
        for i in 0..runs.len() {
            if root(&mut runs, i) == main {
                out[runs[i].row] |= runs[i].mask;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(r0: usize, r1: usize, c0: usize, c1: usize) -> impl Fn(usize, usize) -> bool {
        move |r, c| (r0..r1).contains(&r) && (c0..c1).contains(&c)
    }

    #[test]
    fn specks_go_pinholes_fill_and_the_main_blob_stays() {
        let inside = block(10, 20, 5, 30);
        let small = block(35, 38, 35, 38);
        let image = ContactImage::from_fn(|r, c| {
            let speck = (r, c) == (2, 2) || (r, c) == (9, 4);
            let pinhole = (r, c) == (15, 15);
            (inside(r, c) && !pinhole) || small(r, c) || speck
        });
        let cleaned = clean_contact_image(&image);
        assert_eq!(cleaned.isolated_removed, 1, "the free speck at (2,2)");
        assert_eq!(cleaned.pinholes_filled, 1);
        // The diagonal speck at (9,4) and the 3×3 blob are separate 4-components.
        assert_eq!(cleaned.minor_components_dropped, 1 + 9);
        assert_eq!(cleaned.image, ContactImage::from_fn(&inside));
    }

    /// The reference: every rule taxel by taxel, components by flood fill.
    fn naive_cleanup(image: &ContactImage) -> ContactImage {
        let n = PAD_TAXELS as isize;
        let on = |r: isize, c: isize| image.is_contact(r, c);
        let despeckled = ContactImage::from_fn(|r, c| {
            let (r, c) = (r as isize, c as isize);
            let n8 = (-1..=1).flat_map(|dr| (-1..=1).map(move |dc| (dr, dc)));
            let any8 = n8
                .filter(|&d| d != (0, 0))
                .any(|(dr, dc)| on(r + dr, c + dc));
            let n4 = [(0, 1), (0, -1), (1, 0), (-1, 0)].map(|(dr, dc)| (r + dr, c + dc));
            let all4 = n4
                .iter()
                .all(|&(a, b)| !(0..n).contains(&a) || !(0..n).contains(&b) || on(a, b));
            if on(r, c) { any8 } else { all4 }
        });
        let mut label = vec![usize::MAX; PAD_TAXELS * PAD_TAXELS];
        let mut sizes = Vec::new();
        for start in 0..label.len() {
            if !despeckled.bits()[start] || label[start] != usize::MAX {
                continue;
            }
            let (mut stack, mut size) = (vec![start], 0);
            label[start] = sizes.len();
            while let Some(k) = stack.pop() {
                size += 1;
                let (r, c) = ((k / PAD_TAXELS) as isize, (k % PAD_TAXELS) as isize);
                for (a, b) in [(r, c + 1), (r, c - 1), (r + 1, c), (r - 1, c)] {
                    let j = (a * n + b) as usize;
                    if despeckled.is_contact(a, b) && label[j] == usize::MAX {
                        label[j] = sizes.len();
                        stack.push(j);
                    }
                }
            }
            sizes.push(size);
        }
        let main = (0..sizes.len()).max_by_key(|&l| (sizes[l], std::cmp::Reverse(l)));
        ContactImage::from_fn(|r, c| main.is_some_and(|m| label[r * PAD_TAXELS + c] == m))
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// The row-mask cleanup is the taxel-by-taxel one, on frames of any density.
        #[test]
        fn row_masks_agree_with_the_naive_cleanup(
            bits in proptest::collection::vec(0u8..8, PAD_TAXELS * PAD_TAXELS),
            density in 1u8..8,
        ) {
            let image = ContactImage::from_bits(bits.iter().map(|&b| b < density).collect()).unwrap();
            proptest::prop_assert_eq!(clean_contact_image(&image).image, naive_cleanup(&image));
        }
    }

    #[test]
    fn empty_image_stays_empty() {
        let empty = ContactImage::from_fn(|_, _| false);
        let cleaned = clean_contact_image(&empty);
        assert_eq!(cleaned.image.contact_count(), 0);
        assert_eq!(cleaned.minor_components_dropped, 0);
    }
}
