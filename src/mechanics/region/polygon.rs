//! Validation of simple polygons.

use crate::geometry::{
    Vec2, cross, distance_to_segment, segments_intersect, twice_signed_area, winding_number,
};
use crate::mechanics::MechanicsError;

/// The polygon's vertices, counter-clockwise, after checking that it is finite, has three
/// distinct vertices, a non-zero area and no crossing edges. Repeated consecutive vertices
/// (and a closing copy of the first) are dropped.
pub(super) fn validated_ccw(vertices: &[Vec2]) -> Result<Vec<Vec2>, MechanicsError> {
    if let Some((index, v)) = vertices
        .iter()
        .enumerate()
        .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
    {
        return Err(MechanicsError::NonFiniteVertex {
            index,
            x: v.x,
            y: v.y,
        });
    }
    let mut clean: Vec<Vec2> = Vec::with_capacity(vertices.len());
    for v in vertices {
        if clean.last() != Some(v) {
            clean.push(*v);
        }
    }
    while clean.len() > 1 && clean.first() == clean.last() {
        clean.pop();
    }
    if clean.len() < 3 {
        return Err(MechanicsError::TooFewVertices(clean.len()));
    }
    let extent = clean
        .iter()
        .flat_map(|a| clean.iter().map(move |b| (a - b).norm()))
        .fold(0.0, f64::max);
    let far = clean
        .iter()
        .copied()
        .max_by(|a, b| (a - clean[0]).norm().total_cmp(&(b - clean[0]).norm()))
        .unwrap_or(clean[0]);
    let collinear = clean
        .iter()
        .all(|v| cross(far - clean[0], v - clean[0]).abs() <= 1e-12 * extent * extent);
    if collinear {
        return Err(MechanicsError::DegeneratePolygon);
    }
    check_simple(&clean)?;
    let area2 = twice_signed_area(&clean);
    if area2.abs() <= 1e-12 * extent * extent {
        return Err(MechanicsError::DegeneratePolygon);
    }
    if area2 < 0.0 {
        clean.reverse();
    }
    Ok(clean)
}

/// Refuse crossing or overlapping edges. Adjacent edges share a vertex, so for them only a
/// fold back along the same line counts.
fn check_simple(v: &[Vec2]) -> Result<(), MechanicsError> {
    let n = v.len();
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        let (_, c) = edge((i + 1) % n);
        if cross(b - a, c - b) == 0.0 && (b - a).dot(&(c - b)) < 0.0 {
            return Err(MechanicsError::SelfIntersecting(i, (i + 1) % n));
        }
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (p, q) = edge(j);
            if segments_intersect(a, b, p, q) {
                return Err(MechanicsError::SelfIntersecting(i, j));
            }
        }
    }
    Ok(())
}

/// Whether `p` is inside the polygon and farther than `tolerance` from every edge.
pub(super) fn contains_strictly(vertices: &[Vec2], p: Vec2, tolerance: f64) -> bool {
    let n = vertices.len();
    winding_number(vertices, p) != 0
        && (0..n).all(|i| distance_to_segment(p, vertices[i], vertices[(i + 1) % n]) > tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(list: &[(f64, f64)]) -> Vec<Vec2> {
        list.iter().map(|&(x, y)| Vec2::new(x, y)).collect()
    }

    #[test]
    fn clockwise_input_is_reversed() {
        let v = validated_ccw(&pts(&[(0.0, 0.0), (0.0, 1.0), (1.0, 1.0), (1.0, 0.0)])).unwrap();
        assert!(twice_signed_area(&v) > 0.0);
    }

    #[test]
    fn bad_polygons_are_refused() {
        let bowtie = pts(&[(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        assert!(matches!(
            validated_ccw(&bowtie),
            Err(MechanicsError::SelfIntersecting(..))
        ));
        let line = pts(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)]);
        assert_eq!(validated_ccw(&line), Err(MechanicsError::DegeneratePolygon));
        let two = pts(&[(0.0, 0.0), (1.0, 1.0), (1.0, 1.0), (0.0, 0.0)]);
        assert_eq!(validated_ccw(&two), Err(MechanicsError::TooFewVertices(2)));
        let nan = pts(&[(0.0, 0.0), (f64::NAN, 1.0), (1.0, 0.0)]);
        assert!(matches!(
            validated_ccw(&nan),
            Err(MechanicsError::NonFiniteVertex { index: 1, .. })
        ));
        let spike = pts(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.0), (1.0, 1.0)]);
        assert!(validated_ccw(&spike).is_err());
    }
}
