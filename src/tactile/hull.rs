//! The convex hull of a set of taxels listed in raster order.
//!
//! The preimage centring ([`super::preimage`]) needs, ~50 times per frame, the max and
//! min of a linear function over a list of taxel centres (a support function), which
//! only the list's hull vertices can attain; so each list is cut to its hull once.
//!
//! Written here, not taken from imageproc: `imageproc::geometry::convex_hull` is a
//! Graham scan that sorts the points by angle, and that sort was a sixth of the whole
//! pose's time. The taxels come in raster order (row, then column), already sorted
//! lexicographically, so Andrew's monotone chain (A. M. Andrew, "Another efficient
//! algorithm for convex hulls in two dimensions", 1979) needs one pass each way and no
//! sort.

/// A taxel as (row, column).
pub type Taxel = (i32, i32);

/// The twice-signed area of the triangle (o, a, b): positive when o → a → b turns left.
fn cross(o: Taxel, a: Taxel, b: Taxel) -> i64 {
    let (ax, ay) = (i64::from(a.0 - o.0), i64::from(a.1 - o.1));
    let (bx, by) = (i64::from(b.0 - o.0), i64::from(b.1 - o.1));
    ax * by - ay * bx
}

/// The hull's vertices (no point strictly inside an edge), in one turning order, from
/// distinct taxels sorted lexicographically (raster order), into `hull` (cleared first,
/// its allocation reused: the preimage takes the hulls of eight lists per frame). Fewer
/// than three taxels are their own hull.
pub fn hull_of_raster_ordered_into(taxels: &[Taxel], hull: &mut Vec<Taxel>) {
    debug_assert!(
        taxels.windows(2).all(|w| w[0] < w[1]),
        "not in raster order"
    );
    hull.clear();
    if taxels.len() < 3 {
        hull.extend_from_slice(taxels);
        return;
    }
    let push = |hull: &mut Vec<Taxel>, p: Taxel, floor: usize| {
        while hull.len() >= floor + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0 {
            hull.pop();
        }
        hull.push(p);
    };
    // A taxel with taxels of its own row on both sides lies on the segment between
    // them, so it is no vertex and, the chains popping collinear points, leaves no
    // trace in them: only each row's first and last taxel are pushed (a band along a
    // near-horizontal side has dozens per row).
    let interior = |i: usize| {
        i > 0
            && i + 1 < taxels.len()
            && taxels[i - 1].0 == taxels[i].0
            && taxels[i + 1].0 == taxels[i].0
    };
    for (i, &p) in taxels.iter().enumerate() {
        if !interior(i) {
            push(hull, p, 0);
        }
    }
    // The other chain starts from the last point, which the first chain ends on.
    let floor = hull.len() - 1;
    for (i, &p) in taxels.iter().enumerate().rev().skip(1) {
        if !interior(i) {
            push(hull, p, floor);
        }
    }
    hull.pop(); // the first point again
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hull_of_raster_ordered(taxels: &[Taxel]) -> Vec<Taxel> {
        let mut hull = Vec::new();
        hull_of_raster_ordered_into(taxels, &mut hull);
        hull
    }

    /// Andrew's monotone chain over every taxel, as written before the row filter.
    fn unfiltered_monotone_chain(taxels: &[Taxel]) -> Vec<Taxel> {
        if taxels.len() < 3 {
            return taxels.to_vec();
        }
        let mut hull: Vec<Taxel> = Vec::new();
        let push = |hull: &mut Vec<Taxel>, p: Taxel, floor: usize| {
            while hull.len() >= floor + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0
            {
                hull.pop();
            }
            hull.push(p);
        };
        for &p in taxels {
            push(&mut hull, p, 0);
        }
        let floor = hull.len() - 1;
        for &p in taxels.iter().rev().skip(1) {
            push(&mut hull, p, floor);
        }
        hull.pop();
        hull
    }

    fn support(points: &[Taxel], direction: (f64, f64)) -> f64 {
        points
            .iter()
            .map(|&(r, c)| f64::from(r) * direction.0 + f64::from(c) * direction.1)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    #[test]
    fn a_square_band_keeps_its_corners() {
        let band: Vec<Taxel> = (0..4).flat_map(|r| (0..5).map(move |c| (r, c))).collect();
        let mut hull = hull_of_raster_ordered(&band);
        hull.sort();
        assert_eq!(hull, vec![(0, 0), (0, 4), (3, 0), (3, 4)]);
        let line: Vec<Taxel> = (0..6).map(|c| (2, c)).collect();
        let ends = hull_of_raster_ordered(&line);
        assert_eq!(ends.len(), 2, "{ends:?}");
        assert!(ends.contains(&(2, 0)) && ends.contains(&(2, 5)));
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
        /// Brute force: the max of any linear function over the hull is its max over all
        /// the taxels (to 1e-9), and every hull vertex is one of the taxels.
        #[test]
        fn the_hull_attains_every_support_value(
            mask in proptest::collection::vec(proptest::prelude::any::<bool>(), 0..200),
            angles in proptest::collection::vec(0.0..std::f64::consts::TAU, 16),
        ) {
            let taxels: Vec<Taxel> = mask
                .iter()
                .enumerate()
                .filter(|(_, on)| **on)
                .map(|(k, _)| ((k / 14) as i32, (k % 14) as i32))
                .collect();
            let hull = hull_of_raster_ordered(&taxels);
            proptest::prop_assert!(hull.iter().all(|v| taxels.contains(v)));
            // The same vertices, in the same order, as the chains over every taxel.
            proptest::prop_assert_eq!(&hull, &unfiltered_monotone_chain(&taxels));
            for a in angles {
                let d = (a.cos(), a.sin());
                let (all, on_hull) = (support(&taxels, d), support(&hull, d));
                proptest::prop_assert!((all - on_hull).abs() < 1e-9 || all == on_hull, "{all} vs {on_hull}");
            }
        }
    }
}
