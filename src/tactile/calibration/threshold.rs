//! Choosing the comparator threshold (thesis appendix 2.2/2.4: the array is read through a
//! thresholding comparator, so the contact image depends on the level chosen).
//!
//! - a fixed level, given by the user;
//! - Otsu's level (Otsu 1979, imageproc's `otsu_level`) of the raw levels of frames with
//!   contact: the level that best splits loaded from unloaded taxels. imageproc's level
//!   `l` puts pixels `> l` in the foreground; the protocol's "on" is `≥ L`, so `L = l + 1`;
//! - for comparator-only devices, a sweep: step the hardware threshold, watch the contact
//!   area, and take the middle of the widest plateau, the run of levels over which the
//!   area changes least (relative change per level under a tolerance). The area is first
//!   smoothed by a centred moving average of [`SWEEP_SMOOTHING`] levels: read noise makes
//!   a taxel or two flicker between adjacent levels, which on a ~250-taxel patch is
//!   itself ~1 % per level and would cut a plateau into pieces. On the simulated array
//!   the area falls gently (0.3–0.5 % per level) from level ~5 to ~60 rather than
//!   standing still: the edge taxels' coverage is spread evenly, so there is no sharp
//!   plateau, and the middle of the flat stretch is what is chosen.

use image::GrayImage;
use imageproc::contrast::otsu_level;
use serde::{Deserialize, Serialize};

/// Why a threshold could not be chosen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThresholdError {
    #[error("no frames to choose a threshold from")]
    NoFrames,
    #[error(
        "no contact in the frames: every raw level is at most {max_level}, below the touched level {touched_level}; put a load on the sensor"
    )]
    NoContact { max_level: u8, touched_level: u8 },
    #[error("the sweep has {points} levels with contact; at least 3 are needed")]
    TooFewSweepPoints { points: usize },
    #[error("sweep point at level {level} has area {area}, not a finite number ≥ 0")]
    BadSweepPoint { level: u8, area: f64 },
    #[error(
        "no plateau in the sweep: the area changes by at least {least_change:.4} of itself per level everywhere (tolerance {tolerance})"
    )]
    NoPlateau { least_change: f64, tolerance: f64 },
}

/// How the threshold was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ThresholdMethod {
    Fixed,
    Otsu,
    Sweep,
}

impl ThresholdMethod {
    /// How it was chosen, for people.
    pub fn name(self) -> &'static str {
        match self {
            ThresholdMethod::Fixed => "fixed",
            ThresholdMethod::Otsu => "Otsu's level on raw frames",
            ThresholdMethod::Sweep => "threshold sweep plateau",
        }
    }
}

/// Otsu's threshold level of the pooled raw levels of `frames`, as the protocol's
/// "on ≥ L". Refuses frames without contact (every level below `touched_level`).
pub fn otsu_threshold(frames: &[&[u8]], touched_level: u8) -> Result<u8, ThresholdError> {
    let pooled: Vec<u8> = frames.iter().flat_map(|f| f.iter().copied()).collect();
    if pooled.is_empty() {
        return Err(ThresholdError::NoFrames);
    }
    let max_level = pooled.iter().copied().max().unwrap_or(0);
    if max_level < touched_level.max(1) {
        return Err(ThresholdError::NoContact {
            max_level,
            touched_level,
        });
    }
    let width = u32::try_from(pooled.len()).map_err(|_| ThresholdError::NoFrames)?;
    let image = GrayImage::from_raw(width, 1, pooled).ok_or(ThresholdError::NoFrames)?;
    Ok(otsu_level(&image).saturating_add(1))
}

/// One step of a threshold sweep: the mean contact area (taxels on) at a level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    pub level: u8,
    pub area: f64,
}

/// The plateau a sweep found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plateau {
    /// The chosen level: the middle of the plateau.
    pub level: u8,
    /// First and last level of the plateau.
    pub from_level: u8,
    pub to_level: u8,
    /// Mean area over the plateau, taxels.
    pub area: f64,
    /// The largest relative change per level of the smoothed area inside it.
    pub worst_change: f64,
}

/// Levels in the moving average that smooths a sweep's area (odd).
pub const SWEEP_SMOOTHING: usize = 5;

/// The default plateau tolerance: the area changes by under 1 % of itself per level.
pub const DEFAULT_PLATEAU_TOLERANCE: f64 = 0.01;

/// The widest run of levels whose relative area change per level is at most `tolerance`
/// (see the module docs). Points with no contact, or with most of the pad on (the noise
/// floor at the lowest levels), are left out; points are sorted by level.
pub fn sweep_plateau(
    points: &[SweepPoint],
    taxels: usize,
    tolerance: f64,
) -> Result<Plateau, ThresholdError> {
    if let Some(p) = points
        .iter()
        .find(|p| !(p.area.is_finite() && p.area >= 0.0))
    {
        return Err(ThresholdError::BadSweepPoint {
            level: p.level,
            area: p.area,
        });
    }
    let mut usable: Vec<SweepPoint> = points
        .iter()
        .copied()
        .filter(|p| p.area > 0.0 && p.area < 0.5 * taxels as f64)
        .collect();
    usable.sort_by_key(|p| p.level);
    usable.dedup_by_key(|p| p.level);
    if usable.len() < 3 {
        return Err(ThresholdError::TooFewSweepPoints {
            points: usable.len(),
        });
    }
    let smoothed = moving_average(&usable, SWEEP_SMOOTHING / 2);
    let changes: Vec<f64> = smoothed
        .windows(2)
        .map(|w| relative_change_per_level(w[0], w[1]))
        .collect();
    let mut best: Option<(usize, usize)> = None; // [start, end) in `changes`
    let mut start = 0;
    for i in 0..=changes.len() {
        if i == changes.len() || changes[i] > tolerance {
            let width = |(a, b): (usize, usize)| usable[b].level - usable[a].level;
            if i > start && best.is_none_or(|b| width((start, i)) > width(b)) {
                best = Some((start, i));
            }
            start = i + 1;
        }
    }
    let Some((a, b)) = best else {
        return Err(ThresholdError::NoPlateau {
            least_change: changes.iter().copied().fold(f64::INFINITY, f64::min),
            tolerance,
        });
    };
    let run = &usable[a..=b];
    let middle = (u16::from(run[0].level) + u16::from(run[run.len() - 1].level)) / 2;
    let level = run
        .iter()
        .min_by_key(|p| u16::from(p.level).abs_diff(middle))
        .map_or(run[0].level, |p| p.level);
    Ok(Plateau {
        level,
        from_level: run[0].level,
        to_level: run[run.len() - 1].level,
        area: run.iter().map(|p| p.area).sum::<f64>() / run.len() as f64,
        worst_change: changes[a..b].iter().copied().fold(0.0, f64::max),
    })
}

/// Each point's area replaced by the mean over the `half` points either side (fewer at
/// the ends).
fn moving_average(points: &[SweepPoint], half: usize) -> Vec<SweepPoint> {
    (0..points.len())
        .map(|i| {
            let window = &points[i.saturating_sub(half)..(i + half + 1).min(points.len())];
            SweepPoint {
                level: points[i].level,
                area: window.iter().map(|p| p.area).sum::<f64>() / window.len() as f64,
            }
        })
        .collect()
}

fn relative_change_per_level(p: SweepPoint, q: SweepPoint) -> f64 {
    let dl = f64::from(q.level - p.level).max(1.0);
    (q.area - p.area).abs() / (0.5 * (p.area + q.area)) / dl
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn otsu_splits_two_clusters_and_refuses_no_contact() {
        let mut frame = vec![0u8; 100];
        frame[..30].fill(80);
        frame[30..35].fill(40);
        let level = otsu_threshold(&[&frame], 3).unwrap();
        // the split lies between the clusters: 0 off, 80 on
        assert!(level > 0 && level <= 80, "{level}");
        let on = frame.iter().filter(|&&l| l >= level).count();
        assert!((30..=35).contains(&on), "{on}");
        assert_eq!(
            otsu_threshold(&[&[0u8, 1, 2][..]], 3),
            Err(ThresholdError::NoContact {
                max_level: 2,
                touched_level: 3
            })
        );
        assert_eq!(otsu_threshold(&[], 3), Err(ThresholdError::NoFrames));
    }

    #[test]
    fn the_plateau_is_the_widest_flat_run() {
        // area falls steeply to level 20, is flat 20..=40, falls again after
        let points: Vec<SweepPoint> = (1..=80u8)
            .map(|level| {
                let l = f64::from(level);
                let area = if l < 20.0 {
                    300.0 - 5.0 * l
                } else if l <= 40.0 {
                    200.0
                } else {
                    200.0 - 4.0 * (l - 40.0)
                };
                SweepPoint { level, area }
            })
            .collect();
        let plateau = sweep_plateau(&points, 1936, 0.01).unwrap();
        assert_eq!((plateau.from_level, plateau.to_level), (20, 40));
        assert_eq!(plateau.level, 30);
        assert_eq!(plateau.area, 200.0);
    }

    #[test]
    fn a_sweep_without_contact_or_with_nan_is_refused() {
        let flat_zero: Vec<SweepPoint> = (1..50)
            .map(|level| SweepPoint { level, area: 0.0 })
            .collect();
        assert!(matches!(
            sweep_plateau(&flat_zero, 1936, 0.01),
            Err(ThresholdError::TooFewSweepPoints { points: 0 })
        ));
        let nan = [SweepPoint {
            level: 3,
            area: f64::NAN,
        }];
        assert!(matches!(
            sweep_plateau(&nan, 1936, 0.01),
            Err(ThresholdError::BadSweepPoint { level: 3, .. })
        ));
    }
}
