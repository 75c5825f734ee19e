//! The loop's latency, from a frame's arrival to the board command written for it, over a
//! sliding window (for the status record) and over the whole run.

use std::collections::VecDeque;

/// Latencies (s) of the last `window_s` seconds.
#[derive(Debug, Clone)]
pub struct LatencyWindow {
    window_s: f64,
    samples: VecDeque<(f64, f64)>,
}

impl LatencyWindow {
    pub fn new(window_s: f64) -> Self {
        Self {
            window_s,
            samples: VecDeque::new(),
        }
    }

    /// A latency measured at `t` (s).
    pub fn note(&mut self, t: f64, latency_s: f64) {
        self.samples.push_back((t, latency_s));
        while self
            .samples
            .front()
            .is_some_and(|(t0, _)| t - t0 > self.window_s)
        {
            self.samples.pop_front();
        }
    }

    /// Median and 99th percentile of the window; `None` when it is empty.
    pub fn median_p99(&self) -> Option<(f64, f64)> {
        median_p99(self.samples.iter().map(|(_, l)| *l).collect())
    }
}

/// Median and 99th percentile (nearest rank) of `values`; `None` when empty. NaNs sort
/// last, so they never hide a large latency.
pub fn median_p99(mut values: Vec<f64>) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let rank = |p: f64| {
        let k = (p * values.len() as f64).ceil() as usize;
        values[k.clamp(1, values.len()) - 1]
    };
    Some((rank(0.5), rank(0.99)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank_percentiles_of_one_to_a_hundred() {
        let values: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(median_p99(values), Some((50.0, 99.0)));
        assert_eq!(median_p99(vec![3.0]), Some((3.0, 3.0)));
        assert_eq!(median_p99(Vec::new()), None);
    }

    #[test]
    fn the_window_forgets_old_samples() {
        let mut w = LatencyWindow::new(1.0);
        w.note(0.0, 9.0);
        w.note(0.5, 1.0);
        w.note(1.2, 2.0);
        // 0.0 is more than 1 s before 1.2: only 1.0 and 2.0 remain.
        assert_eq!(w.median_p99(), Some((1.0, 2.0)));
    }
}
