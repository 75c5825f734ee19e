//! Creep compensation: keep the thresholded patch of a constant load constant while the
//! conductive ink creeps (appendix 2.2: "over 700 % in 15 minutes at 10 psi").
//!
//! - With raw levels ([`CreepCompensator`]): each taxel's level is divided by the fitted
//!   law's factor for its own time since load ([`super::onset`]), which estimates the
//!   level it had when loaded, and that is thresholded. A level at the ADC's rail says
//!   only "at least 255", so a saturated taxel keeps its last unsaturated estimate (the
//!   load is constant), or 255/factor when it was never below the rail.
//! - With a comparator-only device ([`compensated_threshold`]): the hardware threshold is
//!   raised by the same factor from the load's onset (the first frame with contact), via
//!   SetThreshold; the taxels all loaded together, as in a grasp, share one onset. The
//!   comparator can go no higher than 255: past the time where `L·factor` reaches it the
//!   schedule is saturated and reported so.

use super::creep::CreepLaw;
use super::file::CreepCalibration;
use super::hold::SATURATED_LEVEL;
use super::onset::LoadOnsets;

/// Divides each taxel's raw level by the creep factor for its time since load.
#[derive(Debug, Clone)]
pub struct CreepCompensator {
    law: CreepLaw,
    /// Per-taxel coefficients overriding the law's `c` (`None`: the sensor's for all).
    coefficients: Option<Vec<f64>>,
    onsets: LoadOnsets,
    last_estimate: Vec<Option<f64>>,
}

impl CreepCompensator {
    /// A compensator for `taxels` taxels with the sensor's `law`.
    pub fn new(law: CreepLaw, taxels: usize, touched_level: u8) -> Self {
        Self {
            law,
            coefficients: None,
            onsets: LoadOnsets::new(taxels, touched_level),
            last_estimate: vec![None; taxels],
        }
    }

    /// The compensator a calibration file's creep section describes (with its per-taxel
    /// coefficients when it has them).
    pub fn from_calibration(creep: &CreepCalibration, taxels: usize, touched_level: u8) -> Self {
        let compensator = Self::new(creep.law(), taxels, touched_level);
        if creep.taxels.is_empty() {
            compensator
        } else {
            compensator.with_taxel_coefficients(creep.taxels.iter().copied())
        }
    }

    /// Use each taxel's own `c` where given (`(taxel, c)`; others keep the sensor's).
    pub fn with_taxel_coefficients(
        mut self,
        taxel_c: impl IntoIterator<Item = (usize, f64)>,
    ) -> Self {
        let mut all = vec![self.law.coefficient; self.onsets.taxels()];
        for (k, c) in taxel_c {
            if let Some(slot) = all.get_mut(k) {
                *slot = c;
            }
        }
        self.coefficients = Some(all);
        self
    }

    /// Compensate with `law` from now on (per-taxel coefficients are dropped), keeping the
    /// load onsets noted so far: a compensator that has watched from the start can be
    /// switched on later with each taxel's whole loaded time.
    pub fn set_law(&mut self, law: CreepLaw) {
        self.law = law;
        self.coefficients = None;
    }

    fn factor(&self, k: usize, loaded_s: f64) -> f64 {
        let law = match &self.coefficients {
            Some(cs) => CreepLaw {
                coefficient: cs[k],
                ..self.law
            },
            None => self.law,
        };
        law.factor(loaded_s)
    }

    /// The compensated level of every taxel of a frame of raw levels taken at `time_s`
    /// (frames in time order): the estimate of its level when it was loaded.
    pub fn compensate(&mut self, time_s: f64, levels: &[u8]) -> Vec<f64> {
        self.onsets.note(time_s, levels);
        (0..self.onsets.taxels())
            .map(|k| {
                let level = levels.get(k).copied().unwrap_or(0);
                let Some(loaded_s) = self.onsets.loaded_for_s(k, time_s) else {
                    self.last_estimate[k] = None;
                    return f64::from(level);
                };
                let estimate = f64::from(level) / self.factor(k, loaded_s);
                if level >= SATURATED_LEVEL {
                    self.last_estimate[k].map_or(estimate, |last| last.max(estimate))
                } else {
                    self.last_estimate[k] = Some(estimate);
                    estimate
                }
            })
            .collect()
    }

    /// The compensated frame thresholded at `threshold` ("on" = level ≥ threshold, the
    /// protocol's rule; the compensated level is compared against `threshold − ½`, the
    /// ADC code boundary, so that with no creep this is exactly the raw rule).
    pub fn thresholded(&mut self, time_s: f64, levels: &[u8], threshold: u8) -> Vec<bool> {
        let boundary = f64::from(threshold) - 0.5;
        self.compensate(time_s, levels)
            .into_iter()
            .map(|x| x >= boundary)
            .collect()
    }
}

/// A comparator threshold raised for creep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScheduledThreshold {
    pub level: u8,
    /// `true` when the wanted level is above 255 and 255 is used instead.
    pub saturated: bool,
}

/// The comparator level that, `loaded_s` after the load came on, fires for the same
/// taxels as `base` did at the onset: the comparator at L fires at volts ≥ (L − ½)/255 of
/// full scale, so `L(t) = (base − ½)·factor(t) + ½`, rounded.
pub fn compensated_threshold(law: CreepLaw, base: u8, loaded_s: f64) -> ScheduledThreshold {
    let wanted = ((f64::from(base) - 0.5) * law.factor(loaded_s) + 0.5).round();
    ScheduledThreshold {
        level: wanted.clamp(0.0, 255.0) as u8,
        saturated: wanted > 255.0,
    }
}

/// The loaded time at which the schedule from `base` reaches the comparator's top, s
/// (`None` if it never does: no creep, or a base already at the top).
pub fn schedule_saturates_after_s(law: CreepLaw, base: u8) -> Option<f64> {
    if law.coefficient <= 0.0 || base == 0 {
        return None;
    }
    let factor = (255.0 - 0.5) / (f64::from(base) - 0.5).max(0.5);
    let decades = (factor - 1.0) / law.coefficient;
    Some(law.time_constant_s * (10f64.powf(decades) - 1.0))
}

/// The load onset of a comparator-only device: the first frame with any taxel on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactOnset {
    onset_s: Option<f64>,
}

impl ContactOnset {
    /// Note a frame at `time_s` with `taxels_on` taxels on; returns the time under load.
    pub fn note(&mut self, time_s: f64, taxels_on: usize) -> Option<f64> {
        match (taxels_on > 0, self.onset_s) {
            (true, None) => self.onset_s = Some(time_s),
            (false, _) => self.onset_s = None,
            _ => {}
        }
        self.onset_s.map(|t0| (time_s - t0).max(0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: CreepLaw = CreepLaw {
        coefficient: 3.8,
        time_constant_s: 10.0,
    };

    #[test]
    fn compensation_undoes_the_law_and_holds_saturated_taxels() {
        let mut comp = CreepCompensator::new(LAW, 2, 3);
        let x0 = [20.0, 100.0];
        for i in 0..=90 {
            let t = f64::from(i) * 10.0;
            let levels: Vec<u8> = x0
                .iter()
                .map(|x| (x * LAW.factor(t)).round().min(255.0) as u8)
                .collect();
            let out = comp.compensate(t, &levels);
            // rounding to a level is the only error: ½ level / factor
            assert!(
                (out[0] - 20.0).abs() <= 0.5 / LAW.factor(t) + 1e-12,
                "t={t}"
            );
            assert!((out[1] - 100.0).abs() <= 0.5, "t={t} {}", out[1]);
        }
    }

    #[test]
    fn per_taxel_coefficients_from_a_calibration_apply_to_their_taxels() {
        let creep = CreepCalibration {
            coefficient: 3.8,
            time_constant_s: 10.0,
            taxels: vec![(1, 1.0)],
            ..CreepCalibration::default()
        };
        let mut comp = CreepCompensator::from_calibration(&creep, 2, 3);
        comp.compensate(0.0, &[10, 10]);
        // taxel 0 grew by the sensor's law, taxel 1 by its own c = 1
        let t = 90.0;
        let own = CreepLaw {
            coefficient: 1.0,
            ..LAW
        };
        let levels = [
            (10.0 * LAW.factor(t)).round() as u8,
            (10.0 * own.factor(t)).round() as u8,
        ];
        let out = comp.compensate(t, &levels);
        assert!(
            (out[0] - 10.0).abs() < 0.5 / LAW.factor(t) + 1e-12,
            "{out:?}"
        );
        assert!(
            (out[1] - 10.0).abs() < 0.5 / own.factor(t) + 1e-12,
            "{out:?}"
        );
    }

    #[test]
    fn no_creep_is_the_raw_rule() {
        let mut comp = CreepCompensator::new(CreepLaw::NONE, 4, 3);
        let levels = [0, 26, 27, 200];
        assert_eq!(
            comp.thresholded(0.0, &levels, 27),
            vec![false, false, true, true]
        );
    }

    #[test]
    fn the_schedule_scales_the_code_boundary_and_saturates_when_it_says() {
        assert_eq!(compensated_threshold(LAW, 27, 0.0).level, 27);
        let at_900 = compensated_threshold(LAW, 27, 900.0);
        let expected = (26.5 * (1.0 + 3.8 * 91f64.log10()) + 0.5).round();
        assert_eq!(f64::from(at_900.level), expected);
        assert!(!at_900.saturated);
        let t_sat = schedule_saturates_after_s(LAW, 40).unwrap();
        assert!(!compensated_threshold(LAW, 40, t_sat * 0.99).saturated);
        assert!(compensated_threshold(LAW, 40, t_sat * 1.01).saturated);
    }

    #[test]
    fn contact_onset_is_the_first_frame_with_contact() {
        let mut onset = ContactOnset::default();
        assert_eq!(onset.note(0.0, 0), None);
        assert_eq!(onset.note(1.0, 5), Some(0.0));
        assert_eq!(onset.note(4.0, 6), Some(3.0));
        assert_eq!(onset.note(5.0, 0), None);
    }
}
