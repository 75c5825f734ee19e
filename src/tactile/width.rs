//! The peg's width learned over a grasp, for the pose estimator's width prior.
//!
//! On one binary frame a short patch with its width free pins its axis angle only to the
//! preimage of two independent digitised edges; told the width, the two sides sample the
//! edge at two phases and the angle is pinned about twice as well (the accuracy test's
//! `Fused` and `FusedKnownWidth` rows for the 4 × 40 mm peg). A grasp holds one peg, so
//! the estimator need not be told: it measures the width on the frames that show it well
//! and, once enough agree, uses their median as the prior ([`super::PoseEstimator`]).
//!
//! A width sample is taken from a model pose that reproduces the frame (its boundary
//! taxels all explained, [`ContactPose::exact`]) on a patch whose sides are long against
//! its width, so that the width's own preimage is short; the most recent samples are
//! kept, so a patch that widens slowly (creep) moves the median with it. The median
//! resists the odd frame the model misreads; the learner forgets everything when the
//! contact is lost (a new grasp may hold another peg). The median is recomputed only
//! when a sample comes in, not on every frame that asks for it.

use std::collections::VecDeque;

use super::pose::{ContactPose, PoseSource};

/// Settings of the width learner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WidthLearnerConfig {
    /// Samples before the median is used as the prior.
    pub min_samples: usize,
    /// Samples kept (the most recent).
    pub max_samples: usize,
    /// Least confidence of a pose to give a sample.
    pub min_confidence: f64,
    /// Least patch area, in squared widths, of a pose to give a sample.
    pub min_aspect: f64,
    /// Largest median absolute deviation (mm) of the samples for their median to be used.
    pub max_spread: f64,
}

impl Default for WidthLearnerConfig {
    fn default() -> Self {
        Self {
            min_samples: 8,
            max_samples: 64,
            min_confidence: 0.5,
            min_aspect: 5.0,
            max_spread: 0.15,
        }
    }
}

/// Width samples of the peg in the grasp, and their median.
#[derive(Debug, Clone, Default)]
pub struct WidthLearner {
    config: WidthLearnerConfig,
    samples: VecDeque<f64>,
    /// The learned width for the current samples.
    learned: Option<f64>,
}

impl WidthLearner {
    pub fn new(config: WidthLearnerConfig) -> Self {
        Self {
            config,
            samples: VecDeque::new(),
            learned: None,
        }
    }

    /// Take the width of `pose` (estimated with the width free) as a sample if the pose
    /// shows it well. Returns whether it was taken.
    pub fn observe(&mut self, pose: &ContactPose) -> bool {
        let Some(width) = pose.width.filter(|w| w.is_finite() && *w > 0.0) else {
            return false;
        };
        let shows_it = pose.source == PoseSource::EdgeModel
            && pose.exact
            && pose.confidence >= self.config.min_confidence
            && pose.area >= self.config.min_aspect * width * width;
        if !shows_it {
            return false;
        }
        if self.samples.len() >= self.config.max_samples.max(1) {
            self.samples.pop_front();
        }
        self.samples.push_back(width);
        self.learned = self.agreed_median();
        true
    }

    /// The learned width (mm): the samples' median, once there are enough and they
    /// agree.
    pub fn width(&self) -> Option<f64> {
        self.learned
    }

    fn agreed_median(&self) -> Option<f64> {
        if self.samples.len() < self.config.min_samples.max(1) {
            return None;
        }
        let samples: Vec<f64> = self.samples.iter().copied().collect();
        let centre = median(&samples);
        let deviations: Vec<f64> = samples.iter().map(|w| (w - centre).abs()).collect();
        (median(&deviations) <= self.config.max_spread).then_some(centre)
    }

    /// Forget the samples (the contact was lost).
    pub fn reset(&mut self) {
        self.samples.clear();
        self.learned = None;
    }

    /// Samples held.
    pub fn sample_count(&self) -> usize {
        self.samples.len()
    }
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tactile::{ContactImage, PoseConfig, estimate_pose};

    /// The exact pose of a 4-taxel-wide strip across the pad.
    fn strip_pose() -> ContactPose {
        let image = ContactImage::from_fn(|r, c| (20..24).contains(&r) && (2..42).contains(&c));
        estimate_pose(&image, &PoseConfig::default()).unwrap()
    }

    #[test]
    fn a_median_of_agreeing_samples_and_nothing_before() {
        let mut learner = WidthLearner::new(WidthLearnerConfig::default());
        let pose = strip_pose();
        for k in 0..7 {
            assert!(learner.observe(&pose), "sample {k}");
            assert_eq!(learner.width(), None, "too few samples");
        }
        assert!(learner.observe(&pose));
        let width = learner.width().expect("eight agreeing samples");
        assert!((width - 4.0 * 1.27).abs() < 0.7, "{width}");
        // A moments pose, or a model pose that does not reproduce its frame, gives no
        // sample.
        let moments = ContactPose {
            source: PoseSource::Moments,
            ..pose.clone()
        };
        assert!(!learner.observe(&moments));
        let inexact = ContactPose {
            exact: false,
            ..pose.clone()
        };
        assert!(!learner.observe(&inexact));
        learner.reset();
        assert_eq!((learner.sample_count(), learner.width()), (0, None));
    }

    #[test]
    fn disagreeing_samples_give_no_width() {
        let mut learner = WidthLearner::new(WidthLearnerConfig::default());
        let pose = strip_pose();
        for k in 0..16 {
            let width = if k % 2 == 0 { 4.0 } else { 5.0 };
            learner.observe(&ContactPose {
                width: Some(width),
                area: 1000.0,
                ..pose.clone()
            });
        }
        assert_eq!(learner.width(), None, "half at 4 mm, half at 5 mm");
    }
}
