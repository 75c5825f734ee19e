//! The rig's two pushers in the lockstep simulation: a prismatic–revolute arm at each end
//! of the peg (one arm cannot push both ends: docs/arm.md), which one is in contact, and
//! the transit that hands the push from one to the other.
//!
//! A transit (the plan's [`TransitModel`]): the pusher in contact lets go and backs off
//! `retract_mm` along its push, where it parks; the other travels from where it parked to
//! its approach point, `retract_mm` behind its end's estimated contact, and approaches
//! that contact at the pushing speed. Nothing pushes the peg meanwhile, so it stays where
//! it is (quasi-static sliding). Every waypoint comes from the estimated pose, as on a
//! real rig; the truth decides only when the approaching pusher touches: when its tip
//! reaches the end's face within the end's width (a V-notch seats on the end's middle),
//! the peg is captured and moves with the tip from then on ([`NetPush`]). A tip that
//! enters the peg anywhere else, or the jaws, is a collision and stops the run.

use crate::arm::board::drive::DriveError;
use crate::arm::cartesian::CartesianConfig;
use crate::arm::kinematics::JointPositions;
use crate::geometry::pad::pad_side;
use crate::geometry::{Pose, Vec2, rotation};
use crate::plan::multi_push::TransitModel;
use crate::runtime::arm_rig::ArmRig;
use crate::telemetry::records::{TransitPhase, TransitRecord};
use crate::world::net_push::NetPush;
use crate::world::peg::{InGraspPeg, PegEnd};
use crate::world::{SlidingBody, SlidingWorld, WorldError};

/// How close (mm) a transit's tip must come to a waypoint: a few revolute counts at the
/// tip (one count ≈ 0.03 mm at R = 100 mm and 20 000 counts/rev).
const WAYPOINT_TOLERANCE_MM: f64 = 0.05;

/// The time constant (s) of a transit's slow-down onto each waypoint: several times the
/// servo's lag (the sim board's motor τ is 10 ms, and the velocity command ramps under the
/// acceleration limit).
const SETTLE_TIME_S: f64 = 0.1;

/// How far (mm) before the estimated contact the approach slows to the pushing speed: the
/// robust margin's 0.5 mm and 1° (a contact 38 mm out moves 0.66 mm per degree) with room.
const APPROACH_SLOW_MM: f64 = 2.0;

/// A transit under way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitMotion {
    pub from: PegEnd,
    pub to: PegEnd,
    pub phase: TransitPhase,
    /// Where the leaving pusher parks (pad frame, mm).
    pub park: Vec2,
    /// Where the arriving pusher starts its approach.
    pub approach: Vec2,
    /// The arriving end's contact as estimated.
    pub contact: Vec2,
}

impl TransitMotion {
    /// The waypoint of the current phase and the pusher that moves to it.
    fn waypoint(&self) -> (PegEnd, Vec2) {
        match self.phase {
            TransitPhase::Retract => (self.from, self.park),
            TransitPhase::Travel => (self.to, self.approach),
            TransitPhase::Approach | TransitPhase::Arrived => (self.to, self.contact),
        }
    }

    /// The record of this phase at `t`.
    pub fn record(&self, t: f64) -> TransitRecord {
        TransitRecord {
            t,
            from: self.from,
            to: self.to,
            phase: self.phase,
            park: [self.park.x, self.park.y],
            approach: [self.approach.x, self.approach.y],
            contact: [self.contact.x, self.contact.y],
        }
    }
}

/// How the pusher at the active end touches the peg.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Touch {
    /// Captured: the peg follows its net push.
    Engaged(NetPush),
    /// Approaching: it captures the end when its tip reaches the end's face.
    Approaching,
    /// Off the peg (a transit's retract and travel).
    Free,
}

/// The two pushers.
pub struct Pushers {
    minus: ArmRig,
    plus: ArmRig,
    active: PegEnd,
    touch: Touch,
    transit: Option<TransitMotion>,
    model: TransitModel,
}

/// Into the peg at `end` (pad frame) for the peg at `pose`.
fn inward(pose: &Pose, end: PegEnd) -> Vec2 {
    pose.direction_to_world(Vec2::new(-end.sign(), 0.0))
}

impl Pushers {
    /// The −x pusher on its end's contact, its link along the end's pure translation line;
    /// the +x pusher parked `model.retract_mm` behind its end, its link along that end's
    /// line (the mirror image).
    pub fn new(
        cartesian: CartesianConfig,
        peg: &InGraspPeg,
        start: &Pose,
        model: TransitModel,
    ) -> Result<Self, String> {
        let home = |end: PegEnd, offset: f64| -> Result<ArmRig, String> {
            let peg = peg.at_end(end);
            let heading = peg.ptl_heading(start).map_err(|e| e.to_string())?;
            let contact = start.to_world(peg.contact_local());
            ArmRig::new(cartesian, contact - inward(start, end) * offset, heading)
                .map_err(|e| e.to_string())
        };
        Ok(Self {
            minus: home(PegEnd::Minus, 0.0)?,
            plus: home(PegEnd::Plus, model.retract_mm)?,
            active: PegEnd::Minus,
            touch: Touch::Engaged(NetPush::default()),
            transit: None,
            model,
        })
    }

    pub fn arm(&self, end: PegEnd) -> &ArmRig {
        match end {
            PegEnd::Minus => &self.minus,
            PegEnd::Plus => &self.plus,
        }
    }

    fn arm_mut(&mut self, end: PegEnd) -> &mut ArmRig {
        match end {
            PegEnd::Minus => &mut self.minus,
            PegEnd::Plus => &mut self.plus,
        }
    }

    /// The end whose pusher the loop drives and observes.
    pub fn active(&self) -> PegEnd {
        self.active
    }

    /// The transit under way, if any.
    pub fn transit(&self) -> Option<&TransitMotion> {
        self.transit.as_ref()
    }

    /// The active pusher's tip from its encoders: the loop's contact.
    pub fn measured_tip(&self) -> Vec2 {
        let arm = self.arm(self.active);
        arm.tip(arm.measured_joints())
    }

    /// The true tip of `end`'s pusher.
    pub fn true_tip(&self, end: PegEnd) -> Vec2 {
        let arm = self.arm(end);
        arm.tip(arm.true_joints())
    }

    /// The active pusher's true joints.
    pub fn true_joints(&self) -> JointPositions {
        self.arm(self.active).true_joints()
    }

    /// Drive the active pusher along `direction` at `speed` for `dt`. The idle one is held (a stop each period also keeps its board's watchdog fed).
    pub fn drive(&mut self, direction: Vec2, speed: f64, dt: f64) -> Result<(), DriveError> {
        let end = self.active;
        self.arm_mut(end.other()).stop();
        self.arm_mut(end).drive(direction, speed, dt)
    }

    /// Stop both pushers smoothly.
    pub fn stop(&mut self) {
        self.minus.stop();
        self.plus.stop();
    }

    /// Both boards' lifecycle, e.g. `active` or `-x: active, +x: faulted`.
    pub fn lifecycle(&self) -> String {
        let (m, p) = (self.minus.lifecycle(), self.plus.lifecycle());
        if m == p {
            format!("{m:?}").to_lowercase()
        } else {
            format!("-x: {m:?}, +x: {p:?}").to_lowercase()
        }
    }

    /// Start handing the push to `to`, from the peg's estimated pose `seen`: the active
    /// pusher lets go (the world stops following it).
    pub fn begin_transit(&mut self, peg: &InGraspPeg, seen: &Pose, to: PegEnd) -> TransitMotion {
        let from = self.active;
        let r = self.model.retract_mm;
        let contact = seen.to_world(peg.end_contact_local(to));
        let motion = TransitMotion {
            from,
            to,
            phase: TransitPhase::Retract,
            park: self.measured_tip() - inward(seen, from) * r,
            approach: contact - inward(seen, to) * r,
            contact,
        };
        // It stays captured while it retracts: it is still moving into the end when the
        // transit begins, and stopping carries it on by V0²/2a; the net push lets go as it
        // backs off (the axes are `holding`).
        self.transit = Some(motion);
        motion
    }

    /// One control period of the transit: drive the moving pusher toward its waypoint
    /// (the transit speed; the approach's last part at `approach_speed`), hold the other.
    /// Returns the new phase when one begins, and `Ok(None)` otherwise; at the end of the
    /// approach the transit is over and the arriving pusher is the active one. The world's
    /// pushed end becomes the arriving end when its approach begins.
    pub fn drive_transit(
        &mut self,
        world: &mut SlidingWorld<InGraspPeg>,
        approach_speed: f64,
        dt: f64,
    ) -> Result<Option<TransitStep>, DriveError> {
        let Some(mut motion) = self.transit else {
            return Ok(None);
        };
        let (end, point) = motion.waypoint();
        let arm = self.arm(end);
        let to_go = point - arm.tip(arm.measured_joints());
        let distance = to_go.norm();
        if distance <= WAYPOINT_TOLERANCE_MM {
            self.arm_mut(end).stop();
            let step = match motion.phase {
                TransitPhase::Retract => {
                    self.touch = Touch::Free;
                    TransitPhase::Travel
                }
                TransitPhase::Travel => {
                    world.body.end = motion.to;
                    if !matches!(self.touch, Touch::Engaged(_)) {
                        self.touch = Touch::Approaching;
                    }
                    TransitPhase::Approach
                }
                TransitPhase::Approach | TransitPhase::Arrived => {
                    self.transit = None;
                    self.active = motion.to;
                    motion.phase = TransitPhase::Arrived;
                    return Ok(Some(TransitStep::Arrived(motion)));
                }
            };
            motion.phase = step;
            self.transit = Some(motion);
            return Ok(Some(TransitStep::Phase(motion)));
        }
        // The approach's last APPROACH_SLOW_MM at the pushing speed: the tip meets the end
        // as a push would.
        let cruise = match motion.phase {
            TransitPhase::Approach if distance <= APPROACH_SLOW_MM => approach_speed,
            _ => self.model.speed_mm_s,
        };
        // Slow down onto the waypoint exponentially: the servo lags the command by tens of
        // ms, so closing the distance in one period overshoots and circles the point.
        let speed = cruise.min(distance / SETTLE_TIME_S).max(0.0);
        let other = end.other();
        self.arm_mut(other).stop();
        self.arm_mut(end).drive(to_go / distance, speed, dt)?;
        Ok(None)
    }

    /// Run both boards for `h` and pass the active pusher's motion to the world (if it
    /// touches the peg); check that no free tip enters the peg or the jaws. `holding`: the
    /// axes are stopping ([`NetPush::step`]).
    pub fn advance(
        &mut self,
        world: &mut SlidingWorld<InGraspPeg>,
        h: f64,
        holding: bool,
        slack_mm: f64,
    ) -> Result<(), WorldError> {
        let moved = [self.minus.advance(h), self.plus.advance(h)];
        let active = self.active_in_world(world);
        let moved_active = moved[usize::from(active == PegEnd::Plus)];
        match &mut self.touch {
            Touch::Engaged(pending) => pending.step(world, moved_active, h, holding, slack_mm)?,
            Touch::Approaching => {
                let tip = self.true_tip(active);
                let n = world
                    .pose
                    .direction_to_world(world.body.push_normal_local());
                let beyond = (tip - world.contact_point()).dot(&n);
                let local = rotation(-world.pose.angle) * (tip - world.pose.position);
                let seat = world.body.contact_local();
                if beyond >= 0.0 && local.y.abs() <= 0.5 * world.body.width_mm {
                    // Captured: the V-notch's flanks seat the end's contact on its apex
                    // (the peg slides across by the offset), and what the tip moved past
                    // the face pushes the peg.
                    let across = world
                        .pose
                        .direction_to_world(Vec2::new(0.0, local.y - seat.y));
                    world.pose.position += across;
                    self.touch = Touch::Engaged(NetPush::carrying(n * beyond, h));
                }
            }
            Touch::Free => {}
        }
        for end in [PegEnd::Minus, PegEnd::Plus] {
            let touching = end == active && matches!(self.touch, Touch::Engaged(_));
            if !touching {
                self.check_clear(world, end)?;
            }
        }
        Ok(())
    }

    /// The end whose pusher the world follows: the arriving end from its approach on.
    fn active_in_world(&self, world: &SlidingWorld<InGraspPeg>) -> PegEnd {
        match self.transit {
            Some(m) if matches!(m.phase, TransitPhase::Approach | TransitPhase::Arrived) => m.to,
            Some(m) => m.from,
            None => world.body.end,
        }
    }

    /// A tip that does not push must be outside the peg and the jaws.
    fn check_clear(&self, world: &SlidingWorld<InGraspPeg>, end: PegEnd) -> Result<(), WorldError> {
        let tip = self.true_tip(end);
        let peg = &world.body;
        let local = rotation(-world.pose.angle) * (tip - world.pose.position);
        // Inside by more than the contact slack of a seated notch.
        let inside = |half: f64, v: f64| v.abs() < half - 0.05;
        if inside(0.5 * peg.length_mm, local.x) && inside(0.5 * peg.width_mm, local.y) {
            return Err(WorldError::PusherCollision(format!(
                "the {} pusher ran into the peg at ({:.2}, {:.2}) mm",
                end.name(),
                tip.x,
                tip.y
            )));
        }
        let side = pad_side();
        if tip.x > 0.0 && tip.x < side && tip.y > 0.0 && tip.y < side {
            return Err(WorldError::PusherCollision(format!(
                "the {} pusher entered the jaws at ({:.2}, {:.2}) mm",
                end.name(),
                tip.x,
                tip.y
            )));
        }
        Ok(())
    }
}

/// What a period of a transit did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TransitStep {
    /// A new phase began.
    Phase(TransitMotion),
    /// The arriving pusher is at its end: the loop drives it from now on.
    Arrived(TransitMotion),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig() -> (Pushers, SlidingWorld<InGraspPeg>) {
        let peg = InGraspPeg::default();
        let side = pad_side();
        let start = Pose::new(0.5 * side, 0.5 * side, 0.0);
        let pushers = Pushers::new(
            CartesianConfig::default(),
            &peg,
            &start,
            TransitModel::default(),
        )
        .expect("both arms reach their ends");
        (
            pushers,
            SlidingWorld::new(peg, start).expect("the peg is on the pad"),
        )
    }

    #[test]
    fn the_pushers_start_at_their_ends() {
        let (p, world) = rig();
        let minus = world
            .pose
            .to_world(world.body.end_contact_local(PegEnd::Minus));
        let plus = world
            .pose
            .to_world(world.body.end_contact_local(PegEnd::Plus));
        // Within one encoder count of the homed tip (0.03 mm).
        assert!((p.true_tip(PegEnd::Minus) - minus).norm() < 0.03);
        let parked = plus + Vec2::new(TransitModel::default().retract_mm, 0.0);
        assert!((p.true_tip(PegEnd::Plus) - parked).norm() < 0.03);
    }

    /// A transit on the still peg hands the push over without moving the peg: retract,
    /// travel, approach in that order, each waypoint reached within the tolerance, and the
    /// peg unmoved (nothing pushes it until the approach touches).
    #[test]
    fn a_transit_hands_the_push_to_the_other_end() {
        let (mut p, mut world) = rig();
        let start = world.pose;
        let peg = world.body;
        let motion = p.begin_transit(&peg, &start, PegEnd::Plus);
        let dt = 0.01;
        let mut phases = vec![motion.phase];
        let mut arrived = false;
        for _ in 0..2000 {
            match p
                .drive_transit(&mut world, 5.0, dt)
                .expect("the arms can drive")
            {
                Some(TransitStep::Phase(m)) => phases.push(m.phase),
                Some(TransitStep::Arrived(_)) => {
                    arrived = true;
                    break;
                }
                None => {}
            }
            for _ in 0..5 {
                // Holding, as the loop runs a transit: the leaving pusher backs off.
                p.advance(&mut world, dt / 5.0, true, 0.1)
                    .expect("no collision");
            }
        }
        assert!(arrived, "the transit never ended: {phases:?}");
        assert_eq!(
            phases,
            [
                TransitPhase::Retract,
                TransitPhase::Travel,
                TransitPhase::Approach
            ]
        );
        assert_eq!(p.active(), PegEnd::Plus);
        assert_eq!(world.body.end, PegEnd::Plus);
        let (dp, da) = world.pose.error_to(&start);
        // The approach stops within the waypoint tolerance of the face: at most that far
        // in, so the peg moved at most 0.05 mm.
        assert!(
            dp <= WAYPOINT_TOLERANCE_MM + 1e-9 && da.abs() < 1e-6,
            "{dp} {da}"
        );
        let minus_contact = start.to_world(peg.end_contact_local(PegEnd::Minus));
        let parked = p.true_tip(PegEnd::Minus);
        assert!(
            (parked - minus_contact).x < -TransitModel::default().retract_mm + 0.1,
            "the −x pusher parked at {parked:?}"
        );
    }
}
