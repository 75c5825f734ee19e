//! Seeded random targets for the in-grasp peg, drawn with no filter: the rotation uniform
//! in ±[`TargetSpec::max_rotation`] (±30° by default), the peg's centre uniform over the
//! disk of radius [`TargetSpec::max_displacement`] (5 mm) about the start's — issue 16's
//! range. No planner decides what is drawn: a target the planner cannot reach is a miss of
//! the run, counted as such (the first wave kept only targets its planner reached, so its
//! campaign measured the filter).
//!
//! The generator is SplitMix64 on the seed: the same seed and settings give the same
//! target on every machine.

use crate::geometry::Pose;

/// The range the targets are drawn from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetSpec {
    /// Largest |rotation| (rad), > 0.
    pub max_rotation: f64,
    /// Largest displacement of the peg's centre (mm), > 0.
    pub max_displacement: f64,
}

impl Default for TargetSpec {
    /// Issue 16's range: ±30°, the centre within 5 mm.
    fn default() -> Self {
        Self {
            max_rotation: 30f64.to_radians(),
            max_displacement: 5.0,
        }
    }
}

/// Why no target was chosen.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TargetError {
    #[error("target range: {0}")]
    BadSpec(String),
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

/// The target for `seed` drawn from `spec` about `start`: the rotation uniform in
/// ±max_rotation, the centre uniform over the disk (r = R√u, the direction uniform).
pub fn seeded_target_in(seed: u64, start: &Pose, spec: &TargetSpec) -> Result<Pose, TargetError> {
    let (rot, disp) = (spec.max_rotation, spec.max_displacement);
    if !(rot.is_finite() && rot > 0.0 && disp.is_finite() && disp > 0.0) {
        return Err(TargetError::BadSpec(format!(
            "the largest rotation and displacement must be finite and > 0, got {rot} rad and \
             {disp} mm"
        )));
    }
    let mut rng = SplitMix64(seed);
    let rotation = rot * (2.0 * rng.uniform() - 1.0);
    let r = disp * rng.uniform().sqrt();
    let a = std::f64::consts::TAU * rng.uniform();
    Ok(Pose::new(
        start.position.x + r * a.cos(),
        start.position.y + r * a.sin(),
        start.angle + rotation,
    ))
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
        let spec = TargetSpec {
            max_rotation: 0.0,
            ..TargetSpec::default()
        };
        let start = Pose::new(27.94, 27.94, 0.0);
        assert!(matches!(
            seeded_target_in(1, &start, &spec),
            Err(TargetError::BadSpec(_))
        ));
    }

    /// 4000 seeds fill the range and stay in it: every target within the bounds, and the
    /// shares of the disk's inner half-radius (¼ of the area) and of |rotation| ≤ 15° (½)
    /// within 3 standard errors (binomial: ≤ 0.021 and 0.024) of uniform.
    #[test]
    fn the_targets_are_uniform_over_the_range() {
        let spec = TargetSpec::default();
        let start = Pose::new(27.94, 27.94, 0.0);
        let n = 4000;
        let (mut inner, mut small) = (0usize, 0usize);
        for seed in 0..n {
            let t = seeded_target_in(seed, &start, &spec).expect("a valid range");
            let (dp, da) = start.error_to(&t);
            assert!(dp <= spec.max_displacement && da.abs() <= spec.max_rotation);
            inner += usize::from(dp <= 0.5 * spec.max_displacement);
            small += usize::from(da.abs() <= 0.5 * spec.max_rotation);
        }
        let share = |k: usize| k as f64 / n as f64;
        assert!((share(inner) - 0.25).abs() <= 0.021, "{}", share(inner));
        assert!((share(small) - 0.5).abs() <= 0.024, "{}", share(small));
    }
}
