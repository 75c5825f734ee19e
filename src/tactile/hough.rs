//! Straight edges by the Hough transform in the normal form, with wrap-around peak
//! finding and a least-squares refinement of each peak.
//!
//! Appendix 2.4 describes the transform in slope–intercept form (b = −x m + y), whose
//! parameter space is unbounded and which cannot represent a vertical edge, the case of a
//! peg lying along the pad's y axis. We use the normal form of Duda and Hart (1972),
//! x cos θ + y sin θ = ρ, with θ ∈ [0, π) and ρ signed and measured from the pad centre,
//! so both parameters are bounded. A line at θ just below π is the line at θ − π with ρ
//! negated; peak finding treats the θ axis as that twisted loop, so a peg along the y axis
//! (normal θ ≈ 0 or ≈ π) gives one peak, not two half-peaks.
//!
//! Each edge point votes only for the normal angles within a gate about its gradient
//! direction (O'Gorman and Clowes 1976): the centre-difference gradient of a bit image is
//! quantised to multiples of 45°, so the gate is wide, but it still halves the votes and
//! keeps a long side from voting for its end.
//!
//! The accumulator's bins only locate a line; its parameters come from the orthogonal
//! least-squares fit of the edge points near the peak ([`super::line_fit`]), so the angle
//! is resolved far below the bin width. That is why imageproc's `detect_lines` is not used
//! here: it fixes the bins at 1° and whole pixels, measures ρ from the image corner,
//! does not wrap its peak suppression at 0°/180°, and returns bins, not fitted lines.

use std::borrow::Cow;
use std::f64::consts::PI;
use std::sync::OnceLock;

use crate::geometry::Vec2;

use super::edges::EdgePoint;
use super::image::{PAD_PITCH_MM, PAD_SIZE_MM, pad_centre};
use super::line_fit::{FittedLine, Scatter, axis_angle_difference, fit_line, wrap_half_turn};

/// Accumulator resolution, gating and peak selection.
#[derive(Debug, Clone, PartialEq)]
pub struct HoughConfig {
    /// Number of θ bins over [0, π).
    pub theta_bins: usize,
    /// ρ bin width (mm).
    pub rho_step: f64,
    /// Half-width (rad) of the gate about each point's gradient direction.
    pub gradient_gate: f64,
    /// Normal-angle windows (centre, half-width, rad) to vote in; empty: all of [0, π).
    pub theta_windows: Vec<(f64, f64)>,
    /// Minimum votes of a peak.
    pub min_votes: u32,
    /// Minimum votes of a peak as a fraction of the strongest.
    pub min_relative_votes: f64,
    /// Non-maximum suppression half-window: (ρ bins, θ bins).
    pub suppression: (usize, usize),
    /// At most this many lines.
    pub max_lines: usize,
    /// Points within this distance of a peak's line (mm) are fitted to it.
    pub fit_band: f64,
}

impl Default for HoughConfig {
    fn default() -> Self {
        Self {
            theta_bins: 360,
            rho_step: PAD_PITCH_MM,
            gradient_gate: 50f64.to_radians(),
            theta_windows: Vec::new(),
            min_votes: 4,
            min_relative_votes: 0.12,
            suppression: (2, 8),
            max_lines: 10,
            fit_band: 1.05 * PAD_PITCH_MM,
        }
    }
}

/// A line found by the transform and refined by least squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoughLine {
    /// Normal angle of the peak bin, in [0, π).
    pub theta_bin: f64,
    /// ρ of the peak bin from the pad centre (mm).
    pub rho_bin: f64,
    /// Votes in the peak bin.
    pub votes: u32,
    /// The least-squares line through the edge points near the peak.
    pub fit: FittedLine,
    /// The scatter of those points, for joint fits of parallel sides.
    pub scatter: Scatter,
    /// Unit normal pointing into the contact region (the mean gradient's side).
    pub inward: Vec2,
}

/// (cos θ_k, sin θ_k) for the bins of [0, π); the default resolution's table is built
/// once per process and borrowed.
fn cos_sin_table(n_theta: usize) -> Cow<'static, [(f64, f64)]> {
    static DEFAULT: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    let build = |n: usize| -> Vec<(f64, f64)> {
        (0..n)
            .map(|k| {
                let (s, c) = (k as f64 * PI / n as f64).sin_cos();
                (c, s)
            })
            .collect()
    };
    let default_bins = HoughConfig::default().theta_bins;
    if n_theta == default_bins {
        Cow::Borrowed(DEFAULT.get_or_init(|| build(default_bins)))
    } else {
        Cow::Owned(build(n_theta))
    }
}

/// Marks a θ bin outside the windows (no column in the accumulator).
const NO_COLUMN: u32 = u32::MAX;

/// The accumulator over the voted θ bins only: `votes[i_rho · n_cols + j]` for the j-th
/// voted bin `columns[j]` (θ fastest: a point's votes in neighbouring θ bins land in
/// neighbouring cells). With windows about the moments' axis that is ~50 of 360 bins,
/// so the array is a few kilobytes, not ~90, and peak finding scans only those.
struct Accumulator {
    n_theta: usize,
    n_rho: usize,
    half_rho: usize,
    rho_step: f64,
    inv_rho_step: f64,
    /// The θ bin of each column, increasing.
    columns: Vec<usize>,
    /// The column of each θ bin, or `NO_COLUMN`.
    slot: Vec<u32>,
    /// (cos θ, sin θ) of each column.
    cos_sin: Vec<(f64, f64)>,
    votes: Vec<u32>,
}

impl Accumulator {
    fn new(config: &HoughConfig) -> Self {
        let n_theta = config.theta_bins.max(4);
        let rho_step = config.rho_step.max(1e-3);
        let half_rho = (PAD_SIZE_MM / std::f64::consts::SQRT_2 / rho_step).ceil() as usize + 1;
        let n_rho = 2 * half_rho + 1;
        let table = cos_sin_table(n_theta);
        let step = PI / n_theta as f64;
        let columns: Vec<usize> = (0..n_theta)
            .filter(|&k| {
                config.theta_windows.is_empty()
                    || config
                        .theta_windows
                        .iter()
                        .any(|&(c, half)| axis_angle_difference(k as f64 * step, c).abs() <= half)
            })
            .collect();
        let mut slot = vec![NO_COLUMN; n_theta];
        for (j, &k) in columns.iter().enumerate() {
            slot[k] = j as u32;
        }
        let cos_sin = columns.iter().map(|&k| table[k]).collect();
        let n_cols = columns.len();
        Self {
            n_theta,
            n_rho,
            half_rho,
            rho_step,
            inv_rho_step: 1.0 / rho_step,
            columns,
            slot,
            cos_sin,
            votes: vec![0; n_cols * n_rho],
        }
    }

    fn n_cols(&self) -> usize {
        self.columns.len()
    }

    fn theta(&self, k: usize) -> f64 {
        k as f64 * PI / self.n_theta as f64
    }

    /// One vote of the point at `d` (from the pad centre) in column `j`.
    #[inline]
    fn vote(&mut self, d: Vec2, j: usize) {
        let (c, s) = self.cos_sin[j];
        // Shifted to be positive so that truncation rounds (no libm `round` per vote).
        let shifted = (d.x * c + d.y * s) * self.inv_rho_step + self.half_rho as f64 + 0.5;
        let i = shifted as usize;
        if shifted >= 0.0 && i < self.n_rho {
            let n_cols = self.columns.len();
            self.votes[i * n_cols + j] += 1;
        }
    }

    /// Votes at (θ bin k, ρ bin i) for any integer k: past either end of [0, π) the line
    /// continues with ρ negated; a bin outside the windows has none.
    fn at(&self, k: isize, i: isize) -> u32 {
        let n = self.n_theta as isize;
        let turns = k.div_euclid(n);
        let k = k.rem_euclid(n) as usize;
        let i = if turns % 2 == 0 {
            i
        } else {
            2 * self.half_rho as isize - i
        };
        let j = self.slot[k];
        if j != NO_COLUMN && (0..self.n_rho as isize).contains(&i) {
            self.votes[i as usize * self.n_cols() + j as usize]
        } else {
            0
        }
    }

    /// Whether the cell (column j, ρ bin i) is the first maximum of its window (ties go
    /// to the earlier bin).
    fn is_peak(&self, j: usize, i: usize, window: (usize, usize)) -> bool {
        let n_cols = self.n_cols();
        let v = self.votes[i * n_cols + j];
        let k = self.columns[j];
        let beaten = |dk: isize, di: isize| {
            let other = self.at(k as isize + dk, i as isize + di);
            other > v || (other == v && (dk, di) < (0, 0))
        };
        // The 8-neighbourhood first: most cells of a ridge fall there, cheaply.
        let near = [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ];
        // Columns j ± 1 are bins k ± 1 inside a window: direct indexing, no wrap.
        let interior = (1..n_cols - 1).contains(&j)
            && self.columns[j - 1] + 1 == k
            && self.columns[j + 1] == k + 1
            && (1..self.n_rho - 1).contains(&i);
        if interior {
            let at = |dk: isize, di: isize| {
                self.votes[(i as isize + di) as usize * n_cols + (j as isize + dk) as usize]
            };
            if near.iter().any(|&(dk, di)| {
                let other = at(dk, di);
                other > v || (other == v && (dk, di) < (0, 0))
            }) {
                return false;
            }
        } else if near.iter().any(|&(dk, di)| beaten(dk, di)) {
            return false;
        }
        let (wr, wt) = (window.0 as isize, window.1 as isize);
        !(-wt..=wt).any(|dk| (-wr..=wr).any(|di| (dk, di) != (0, 0) && beaten(dk, di)))
    }
}

/// Vote for the bins of one point: in window mode every column whose normal is within
/// the gate of the point's gradient direction; over all angles the bins of the gate.
fn vote_point(acc: &mut Accumulator, config: &HoughConfig, d: Vec2, gradient: Vec2) {
    if !config.theta_windows.is_empty() {
        let g = gradient.normalize();
        let cos_gate = config.gradient_gate.cos();
        for j in 0..acc.n_cols() {
            let (c, s) = acc.cos_sin[j];
            if (g.x * c + g.y * s).abs() >= cos_gate {
                acc.vote(d, j);
            }
        }
        return;
    }
    let n = acc.n_theta as isize;
    let step = PI / acc.n_theta as f64;
    let span = (config.gradient_gate / step).floor() as isize;
    let centre = ((gradient.y.atan2(gradient.x) / step).round() as isize).rem_euclid(n);
    let span = span.min((n - 1) / 2);
    for k in centre - span..=centre + span {
        let k = if k < 0 {
            k + n
        } else if k >= n {
            k - n
        } else {
            k
        };
        // Without windows every bin is a column, in order.
        acc.vote(d, k as usize);
    }
}

/// Hough lines of the edge points, strongest first, each refined by least squares.
pub fn hough_lines(points: &[EdgePoint], config: &HoughConfig) -> Vec<HoughLine> {
    let mut acc = Accumulator::new(config);
    let origin = pad_centre();
    for p in points {
        vote_point(&mut acc, config, p.position - origin, p.gradient);
    }
    let peaks = find_peaks(&acc, config);
    let mut lines: Vec<HoughLine> = peaks
        .into_iter()
        .filter_map(|(k, i, votes)| {
            let theta = acc.theta(k);
            let rho = (i as f64 - acc.half_rho as f64) * acc.rho_step;
            refine_peak(points, theta, rho, votes, config)
        })
        .collect();
    dedupe_refined(&mut lines);
    lines
}

/// The peaks as (θ bin, ρ bin, votes), strongest first.
fn find_peaks(acc: &Accumulator, config: &HoughConfig) -> Vec<(usize, usize, u32)> {
    let strongest = acc.votes.iter().copied().max().unwrap_or(0);
    let floor = config
        .min_votes
        .max((config.min_relative_votes * f64::from(strongest)).ceil() as u32)
        .max(1);
    let mut peaks = Vec::new();
    let n_cols = acc.n_cols();
    for i in 0..acc.n_rho {
        for j in 0..n_cols {
            let v = acc.votes[i * n_cols + j];
            if v >= floor && acc.is_peak(j, i, config.suppression) {
                peaks.push((acc.columns[j], i, v));
            }
        }
    }
    peaks.sort_by(|a, b| b.2.cmp(&a.2).then((a.0, a.1).cmp(&(b.0, b.1))));
    peaks.truncate(config.max_lines);
    peaks
}

/// The least-squares line of the points near the peak line whose gradient agrees with
/// it, fitted twice (the second time about the first fit).
fn refine_peak(
    points: &[EdgePoint],
    theta: f64,
    rho: f64,
    votes: u32,
    config: &HoughConfig,
) -> Option<HoughLine> {
    let origin = pad_centre();
    let normal = Vec2::new(theta.cos(), theta.sin());
    // |angle(g) − θ| mod π within the gate ⟺ |g·n| ≥ |g| cos(gate).
    let cos_gate = config.gradient_gate.cos();
    let agrees = |p: &EdgePoint| p.gradient.dot(&normal).abs() >= p.gradient.norm() * cos_gate;
    let near: Vec<&EdgePoint> = points
        .iter()
        .filter(|p| {
            agrees(p) && ((p.position - origin).dot(&normal) - rho).abs() <= config.fit_band
        })
        .collect();
    let inward_sign = near
        .iter()
        .map(|p| p.gradient.dot(&normal))
        .sum::<f64>()
        .signum();
    let same_side = |p: &EdgePoint| agrees(p) && p.gradient.dot(&normal) * inward_sign > 0.0;
    let side: Vec<Vec2> = near
        .iter()
        .filter(|p| same_side(p))
        .map(|p| p.position)
        .collect();
    let mut fit = fit_line(&side)?;
    let mut band = side;
    for _ in 0..2 {
        band = points
            .iter()
            .filter(|p| same_side(p) && fit.signed_distance(p.position).abs() <= config.fit_band)
            .map(|p| p.position)
            .collect();
        fit = fit_line(&band)?;
    }
    let mut inward = fit.normal();
    if inward.dot(&normal) * inward_sign < 0.0 {
        inward = -inward;
    }
    Some(HoughLine {
        theta_bin: wrap_half_turn(theta),
        rho_bin: rho,
        votes,
        fit,
        scatter: Scatter::of(band.iter().copied()),
        inward,
    })
}

/// Drop a refined line that repeats a stronger one (same side, same line within a pitch).
fn dedupe_refined(lines: &mut Vec<HoughLine>) {
    let mut kept: Vec<HoughLine> = Vec::with_capacity(lines.len());
    for line in lines.drain(..) {
        let repeats = kept.iter().any(|k| {
            k.inward.dot(&line.inward) > 0.9
                && k.fit.signed_distance(line.fit.centroid).abs() < PAD_PITCH_MM
        });
        if !repeats {
            kept.push(line);
        }
    }
    *lines = kept;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::edges::centre_difference_edges;
    use crate::tactile::image::ContactImage;

    #[test]
    fn a_vertical_band_gives_one_line_per_side_across_the_wrap() {
        // Columns 20..25, all rows: two vertical edges, normal θ = 0 ≡ π.
        let img = ContactImage::from_fn(|_, c| (20..25).contains(&c));
        let lines = hough_lines(&centre_difference_edges(&img), &HoughConfig::default());
        assert_eq!(lines.len(), 2, "{lines:?}");
        for line in &lines {
            assert!(axis_angle_difference(line.fit.direction, PI / 2.0).abs() < 1e-9);
            let x = line.fit.centroid.x / PAD_PITCH_MM;
            assert!((x - 20.0).abs() < 1e-9 || (x - 25.0).abs() < 1e-9, "{x}");
            assert_eq!(line.fit.count, 88);
            // The inward normal points towards the band's middle.
            assert!(line.inward.x * (22.5 - x) > 0.0);
        }
    }

    /// A single digital edge 44 taxels long pins its direction to a few tenths of a
    /// degree (its staircase is deterministic quantisation noise), whatever the bins.
    #[test]
    fn a_slanted_side_is_resolved_below_the_bin() {
        // A half-plane y > 20p + tan(7.3°)(x − 22p): one long edge across the pad.
        let t = 7.3f64.to_radians().tan();
        let img = ContactImage::from_fn(|r, c| (r as f64 - 19.5) > t * (c as f64 - 21.5));
        let config = HoughConfig {
            theta_bins: 36,
            ..HoughConfig::default()
        };
        let lines = hough_lines(&centre_difference_edges(&img), &config);
        let err = axis_angle_difference(lines[0].fit.direction, 7.3f64.to_radians());
        assert!(err.abs() < 0.4f64.to_radians(), "{}", err.to_degrees());
    }
}
