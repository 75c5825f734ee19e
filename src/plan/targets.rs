//! Seeded random targets for the in-grasp peg (issue 8: "a rotation of 10° to 45° and a
//! displacement of up to 10 mm that the pad allows"), so that each seed is another
//! reorientation.
//!
//! "That the pad allows" is decided by the planner the run will use: a candidate is kept
//! only when the configured strategy finds a feasible plan to it from the start (every
//! step pushable, in the band, the peg's centre on the pad and the pushed end off the jaw,
//! [`super::reorient::feasible_plan`]). Candidates are drawn by rejection:
//!
//! - the rotation's magnitude uniform in the range, its sign ±1 with equal odds (the
//!   centred peg is mirror-symmetric about its axis, so both senses are equally allowed);
//! - the displacement uniform over the half disk of the given radius on the side of the
//!   peg's far end. A push only pushes: the turn's sense follows the side of the locus its
//!   centre lies on ([`crate::plan::push_requirement`]), so every pushable arc carries the
//!   peg's centre, which lies between the contact and the locus line, toward the far end
//!   (into the grasp), and no plan reaches a target displaced out of it. Drawing from the
//!   other half would only be rejected.
//!
//! The generator is SplitMix64 on the seed: the same seed and settings give the same
//! target on every machine. In this geometry (peg 6.35 × 76.2 mm centred on the 55.88 mm
//! pad, pushed at its end, band 2°–80°) the pad allows rotations up to about 25°, with the
//! peg's centre pushed 2–6 mm into the grasp and at most 2 mm across: about one candidate
//! in 370 is kept (docs/runtime.md), some 20 s of planning for 20 targets in a release
//! build.

use crate::geometry::Pose;
use crate::plan::sequencer::{ReorientConfig, feasible_plan_for, plan_request};
use crate::world::peg::InGraspPeg;

/// The range the targets are drawn from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetSpec {
    /// |rotation| range (rad), 0 < min ≤ max.
    pub rotation: (f64, f64),
    /// Largest displacement of the peg's centre (mm), > 0.
    pub max_displacement: f64,
    /// Candidates drawn before giving up.
    pub max_attempts: usize,
}

impl Default for TargetSpec {
    /// Issue 8's range: 10°–45°, up to 10 mm; 20 000 candidates (the pad keeps about one
    /// in 370, so a miss is a (1 − 1/370)^20000 ≈ 10⁻²³ event).
    fn default() -> Self {
        Self {
            rotation: (10f64.to_radians(), 45f64.to_radians()),
            max_displacement: 10.0,
            max_attempts: 20_000,
        }
    }
}

/// Why no target was chosen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TargetError {
    #[error("target range: {0}")]
    BadSpec(String),
    #[error("none of {attempts} candidates (seed {seed}) has a feasible plan: {last}")]
    NoneFeasible {
        seed: u64,
        attempts: usize,
        last: String,
    },
}

/// SplitMix64 (Steele, Lea, Flood 2014): a 64-bit state stepped by the golden-ratio
/// increment and mixed; uniform doubles from the top 53 bits.
#[derive(Debug, Clone)]
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The target for `seed` drawn from `spec`, kept when `reorient`'s strategy plans a
/// feasible path to it from `start` (module docs).
pub fn seeded_target_in(
    seed: u64,
    peg: &InGraspPeg,
    start: &Pose,
    reorient: &ReorientConfig,
    spec: &TargetSpec,
) -> Result<Pose, TargetError> {
    let (lo, hi) = spec.rotation;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
        return Err(TargetError::BadSpec(format!(
            "the rotation range must satisfy 0 < min ≤ max, got {lo}..{hi} rad"
        )));
    }
    if !(spec.max_displacement.is_finite() && spec.max_displacement > 0.0) {
        return Err(TargetError::BadSpec(format!(
            "the largest displacement must be finite and > 0 mm, got {}",
            spec.max_displacement
        )));
    }
    let request = plan_request(reorient, peg, start).map_err(TargetError::BadSpec)?;
    let mut rng = SplitMix64(seed);
    // The far end's direction at the start: the body's +x axis.
    let inward = start.angle;
    let mut last = String::from("no candidate drawn");
    for _ in 0..spec.max_attempts {
        let magnitude = lo + (hi - lo) * rng.uniform();
        let sign = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        // Uniform over the half disk: r = R √u, the angle within ±90° of the inward axis.
        let r = spec.max_displacement * rng.uniform().sqrt();
        let a = inward + std::f64::consts::PI * (rng.uniform() - 0.5);
        let target = Pose::new(
            start.position.x + r * a.cos(),
            start.position.y + r * a.sin(),
            start.angle + sign * magnitude,
        );
        match feasible_plan_for(reorient, &request, start, &target) {
            Ok(_) => return Ok(target),
            Err(why) => last = why,
        }
    }
    Err(TargetError::NoneFeasible {
        seed,
        attempts: spec.max_attempts,
        last,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // The reference implementation's first outputs for seed 1234567.
        let mut g = SplitMix64(1_234_567);
        assert_eq!(g.next_u64(), 6_457_827_717_110_365_317);
        assert_eq!(g.next_u64(), 3_203_168_211_198_807_973);
    }

    #[test]
    fn refuses_an_empty_range() {
        let c = crate::plan::sequencer::ReorientConfig::default();
        let spec = TargetSpec {
            rotation: (0.5, 0.2),
            ..TargetSpec::default()
        };
        assert!(matches!(
            seeded_target_in(
                1,
                &InGraspPeg::default(),
                &Pose::new(27.94, 27.94, 0.0),
                &c,
                &spec
            ),
            Err(TargetError::BadSpec(_))
        ));
    }
}
