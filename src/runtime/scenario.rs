//! The scenario a run is set up from: the peg, where it starts and where it should go, how
//! the loop senses it, the sequencer's, the supervisor's and the arm's settings, the
//! control period. One value describes a run wherever it runs — the lockstep simulation,
//! the real-time pipeline, a recording's metadata, the TOML settings (`settings.rs`), the
//! seeded target generator.

use crate::arm::cartesian::CartesianConfig;
use crate::geometry::Pose;
use crate::plan::sequencer::ReorientConfig;
use crate::runtime::supervisor::SupervisorConfig;
use crate::scan::ScanSettings;
use crate::scan::sim::SimConfig;
use crate::world::peg::InGraspPeg;
use reorient_sensor::protocol::FrameMode;

/// How the loop sees the peg.
#[derive(Debug, Clone, PartialEq)]
pub enum Sensing {
    /// The world's true pose and pure translation line.
    Ideal,
    /// The simulated tactile scanner and the pose estimator.
    Tactile(SimConfig),
}

/// The settings of a run of the in-grasp peg.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub peg: InGraspPeg,
    pub start: Pose,
    pub target: Pose,
    pub reorient: ReorientConfig,
    pub supervisor: SupervisorConfig,
    /// Control period (s): the scanner's frame period in the full runtime.
    pub control_dt: f64,
    /// Physics steps per control period.
    pub physics_substeps: usize,
    pub cartesian: CartesianConfig,
    pub sensing: Sensing,
    /// How the simulated scanner sends its frames (tactile sensing): comparator bits (the
    /// default scenario), or raw levels with the bits thresholded from them — what the
    /// dashboard's heat map, histogram and creep hold test need.
    pub frame_mode: FrameMode,
    /// How far (mm) the pusher may back off along the peg's axis before the V-notch lets
    /// the end go: the servos move the tip by whole encoder counts (a revolute count is
    /// about 0.1 mm at the tip), so over a physics step the tip can jitter backwards while
    /// its net motion pushes. The world moves the peg only by net pushing motion; a net
    /// separation beyond this is contact lost.
    pub contact_slack_mm: f64,
    /// The scanner's comparator threshold (0–255 of the ADC's scale): the calibration's
    /// level when one is loaded; default 27, a half-covered taxel under the 10 psi grip.
    pub threshold: u8,
}

impl Default for Scenario {
    fn default() -> Self {
        let side = crate::geometry::pad::pad_side();
        Self {
            peg: InGraspPeg::default(),
            start: Pose::new(0.5 * side, 0.5 * side, 0.0),
            // One that the pad allows (runtime::targets): 12° with the centre 5 mm in.
            target: Pose::new(0.5 * side + 5.0, 0.5 * side - 1.0, 12f64.to_radians()),
            reorient: ReorientConfig::default(),
            // The sequencer stops 0.1 inside 1 mm and 1° on what it sees (ReorientConfig's
            // tolerances: the smooth stop carries the peg on a little after the check);
            // the supervisor judges the truth against the criterion itself.
            supervisor: SupervisorConfig::default(),
            control_dt: 0.01,
            physics_substeps: 5,
            cartesian: CartesianConfig::default(),
            sensing: Sensing::Ideal,
            frame_mode: FrameMode::Bits,
            contact_slack_mm: 0.1,
            threshold: ScanSettings::default().threshold,
        }
    }
}

/// The target for `seed` about the scenario's start, from issue 16's range with no filter
/// ([`crate::plan::targets`]).
pub fn seeded_target(
    seed: u64,
    config: &Scenario,
) -> Result<Pose, crate::plan::targets::TargetError> {
    crate::plan::targets::seeded_target_in(
        seed,
        &config.start,
        &crate::plan::targets::TargetSpec::default(),
    )
}
