//! The simulated board under the cartesian velocity controller (thesis Fig. 3.5): tip
//! velocity tracking after the acceleration transient, the watchdog, the singular margin,
//! faults and bad input. Virtual clock throughout; no sleeps.

use reorient::arm::board::drive::{DriveError, JointEncoders, drive_tip_velocity};
use reorient::arm::board::sim::{SimBoard, SimBoardConfig};
use reorient::arm::board::{
    Axis, AxisSet, Board, BoardError, BoardLifecycle, BoardSetup, Breakpoint, Fault, Status,
    StopKind, Trajectory,
};
use reorient::arm::cartesian::{
    CartesianConfig, CartesianError, CartesianVelocityController, SingularPolicy, ToolVelocity,
};
use reorient::arm::kinematics::{JointPositions, rotation_tool_to_base};

const DT: f64 = 0.01;

struct Rig {
    board: SimBoard,
    encoders: JointEncoders,
    controller: CartesianVelocityController,
}

/// A rig with its encoders homed at d = `d` mm, θ = `theta_deg`.
fn rig_at(d: f64, theta_deg: f64, policy: SingularPolicy) -> Rig {
    rig(
        JointPositions {
            d,
            theta: theta_deg.to_radians(),
        },
        policy,
    )
}

fn rig(home: JointPositions, policy: SingularPolicy) -> Rig {
    let config = CartesianConfig {
        singular_policy: policy,
        ..CartesianConfig::default()
    };
    let controller = CartesianVelocityController::new(config).unwrap();
    let (prismatic_acc, revolute_acc) = controller.acceleration_words().unwrap();
    let mut board = SimBoard::new(SimBoardConfig::default()).unwrap();
    let setup = BoardSetup {
        acceleration: [revolute_acc, prismatic_acc],
        ..BoardSetup::default()
    };
    board.configure(&setup).unwrap();
    board.activate().unwrap();
    Rig {
        board,
        encoders: JointEncoders {
            conversion: config.conversion,
            home,
        },
        controller,
    }
}

/// Whether every shaft moves less than two counts over the next 0.1 s (a servo on integer
/// counts holds to within a count, so "at rest" means no net motion).
fn at_rest(board: &mut SimBoard) -> bool {
    let before = Axis::ALL.map(|a| board.motor_state(a).position);
    board.advance(0.1);
    let moved = Axis::ALL.map(|a| board.motor_state(a).position - before[a.index()]);
    eprintln!("at_rest: moved {moved:?} counts in 0.1 s");
    moved.iter().all(|m| m.abs() < 2.0)
}

/// The true (unquantised) joint positions of the simulated arm.
fn true_joints(rig: &Rig) -> JointPositions {
    let c = rig.encoders.conversion;
    JointPositions {
        d: rig.encoders.home.d
            + rig.board.motor_state(Axis::Prismatic).position / c.prismatic_counts_per_mm(),
        theta: rig.encoders.home.theta
            + rig.board.motor_state(Axis::Revolute).position / c.revolute_counts_per_rad(),
    }
}

/// Tracking samples: per control period, the time at its end, the true tip position
/// (base frame) and the commanded tip displacement over the period (the tool-frame
/// velocity rotated to the base frame at the period's start, times dt).
struct TrackLog {
    times: Vec<f64>,
    tips: Vec<nalgebra::Vector2<f64>>,
    commanded: Vec<nalgebra::Vector2<f64>>,
}

/// Run the loop for `duration`, logging the true tip motion.
fn track(rig: &mut Rig, tip: ToolVelocity, duration: f64) -> TrackLog {
    let geometry = rig.controller.config().geometry;
    let mut log = TrackLog {
        times: vec![rig.board.now()],
        tips: vec![geometry.tip_position(true_joints(rig))],
        commanded: vec![],
    };
    let steps = (duration / DT).round() as usize;
    for _ in 0..steps {
        drive_tip_velocity(&mut rig.board, &rig.encoders, &mut rig.controller, tip, DT).unwrap();
        let theta = true_joints(rig).theta;
        let t0 = rig.board.now();
        rig.board.advance(DT);
        let elapsed = rig.board.now() - t0;
        log.commanded
            .push(rotation_tool_to_base(theta) * nalgebra::Vector2::new(tip.x, tip.y) * elapsed);
        log.times.push(rig.board.now());
        log.tips.push(geometry.tip_position(true_joints(rig)));
    }
    log
}

/// Relative error of the tip velocity averaged over sliding windows of `window` periods:
/// (window end time, |true displacement − commanded displacement| / commanded length).
fn windowed_errors(log: &TrackLog, window: usize) -> Vec<(f64, f64)> {
    (window..log.tips.len())
        .map(|end| {
            let start = end - window;
            let moved = log.tips[end] - log.tips[start];
            let wanted: nalgebra::Vector2<f64> = log.commanded[start..end].iter().sum();
            (log.times[end], (moved - wanted).norm() / wanted.norm())
        })
        .collect()
}

/// The start time of the first window after which every window's error is below
/// `tolerance`.
fn settling_time(errors: &[(f64, f64)], tolerance: f64, window: f64) -> Option<f64> {
    let last_bad = errors.iter().rposition(|(_, e)| *e >= tolerance);
    match last_bad {
        None => Some(errors.first()?.0 - window),
        Some(i) if i + 1 < errors.len() => Some(errors[i + 1].0 - window),
        Some(_) => None,
    }
}

#[test]
fn tip_velocity_is_tracked_within_two_percent_after_the_transient() {
    let mut rig = rig_at(60.0, 20.0, SingularPolicy::Scale);
    let tip = ToolVelocity::from_push(0.3, 5.0);
    let log = track(&mut rig, tip, 4.0);
    let window = 20; // 0.2 s
    let errors = windowed_errors(&log, window);
    let settle =
        settling_time(&errors, 0.02, window as f64 * DT).expect("the error settles below 2 %");
    let after: Vec<f64> = errors
        .iter()
        .filter(|(t, _)| *t - window as f64 * DT >= settle)
        .map(|(_, e)| *e)
        .collect();
    let worst = after.iter().cloned().fold(0.0, f64::max);
    let rms = (after.iter().map(|e| e * e).sum::<f64>() / after.len() as f64).sqrt();
    eprintln!(
        "tracking (0.2 s windows): transient {settle:.3} s, then worst {:.3} %, rms {:.3} %",
        worst * 100.0,
        rms * 100.0
    );
    assert!(settle < 0.5, "transient {settle} s");
    assert!(worst < 0.02 && rms < 0.01, "worst {worst}, rms {rms}");
    assert_eq!(rig.board.lifecycle(), BoardLifecycle::Active);
}

#[test]
fn watchdog_stops_the_axes_when_commands_stop() {
    let mut rig = rig_at(60.0, 0.0, SingularPolicy::Scale);
    track(&mut rig, ToolVelocity::from_push(0.0, 5.0), 0.5);
    let last = rig.board.last_command_time();
    let timeout = BoardSetup::default().watchdog_timeout;
    while rig.board.lifecycle() == BoardLifecycle::Active {
        rig.board.sample();
        assert!(
            rig.board.now() - last < timeout + 0.01,
            "watchdog never tripped"
        );
    }
    let tripped = rig.board.watchdog_trip_time().unwrap();
    let late = tripped - last - timeout;
    eprintln!(
        "watchdog: tripped {:.3} ms after the last command (timeout {:.0} ms, late by {:.3} ms)",
        (tripped - last) * 1e3,
        timeout * 1e3,
        late * 1e3
    );
    assert!((0.0..=rig.board.sample_period() + 1e-12).contains(&late));
    assert_eq!(
        rig.board.lifecycle(),
        BoardLifecycle::Error(Fault::WatchdogExpired)
    );
    // Abrupt stop: the servo holds, the shafts come to rest.
    // The listing's PI gains (kd = 0) ring for about 0.2 s after an abrupt stop from speed.
    rig.board.advance(0.3);
    assert!(
        at_rest(&mut rig.board),
        "the axes still move after the watchdog stop"
    );
    for axis in Axis::ALL {
        assert!(
            rig.board
                .read_status(axis)
                .unwrap()
                .has(Status::TRAJECTORY_COMPLETE)
        );
    }
    let err = rig
        .board
        .load_trajectory(Axis::Prismatic, Trajectory::velocity(1000, true))
        .unwrap_err();
    assert_eq!(err, BoardError::Faulted(Fault::WatchdogExpired));
    // The way back: recover, configure, activate.
    rig.board.recover().unwrap();
    rig.board.configure(&BoardSetup::default()).unwrap();
    rig.board.activate().unwrap();
    assert_eq!(rig.board.lifecycle(), BoardLifecycle::Active);
}

#[test]
fn singular_region_is_refused_with_the_axes_stopped() {
    let mut rig = rig_at(100.0, 85.0, SingularPolicy::Refuse);
    let err = drive_tip_velocity(
        &mut rig.board,
        &rig.encoders,
        &mut rig.controller,
        ToolVelocity::from_push(0.0, 5.0),
        DT,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            DriveError::Refused(CartesianError::SingularRegion { .. })
        ),
        "{err}"
    );
    assert!(at_rest(&mut rig.board), "never started, so at rest at once");
}

#[test]
fn singular_region_is_crossed_slowly_with_scaling() {
    // Rotate toward θ = 90° with a pure Ŷ₃ push: θ̇ = v/R outside the margin, scaled by
    // (cos θ / sin 10°)² inside it, so θ approaches 90° without ever commanding huge rates.
    let mut rig = rig_at(100.0, 75.0, SingularPolicy::Scale);
    let tip = ToolVelocity::from_push(std::f64::consts::FRAC_PI_2, 5.0);
    let mut max_rate: f64 = 0.0;
    for _ in 0..600 {
        let cmd = drive_tip_velocity(&mut rig.board, &rig.encoders, &mut rig.controller, tip, DT)
            .unwrap();
        max_rate = max_rate.max(cmd.rates.theta_dot.abs());
        rig.board.advance(DT);
    }
    let theta = true_joints(&rig).theta.to_degrees();
    eprintln!("scaled approach: θ after 6 s = {theta:.3}°, max θ̇ = {max_rate:.4} rad/s");
    assert!(theta > 80.0 && theta < 90.0, "θ = {theta}");
    assert!(max_rate <= 5.0 / 100.0 + 1e-9);
}

#[test]
fn bad_input_is_refused_with_the_axes_stopped() {
    let mut rig = rig_at(60.0, 0.0, SingularPolicy::Scale);
    track(&mut rig, ToolVelocity::from_push(0.0, 5.0), 0.3);
    let nan = ToolVelocity {
        x: f64::NAN,
        y: 1.0,
    };
    let err = drive_tip_velocity(&mut rig.board, &rig.encoders, &mut rig.controller, nan, DT)
        .unwrap_err();
    assert!(err.to_string().contains("must be finite"), "{err}");
    rig.board.advance(0.3);
    assert!(
        at_rest(&mut rig.board),
        "the axes still move after refusing NaN"
    );
    // Nobody commanded anything for 0.4 s: the watchdog has tripped too. Back to work.
    assert_eq!(
        rig.board.lifecycle(),
        BoardLifecycle::Error(Fault::WatchdogExpired)
    );
    rig.board.recover().unwrap();
    rig.board.configure(&BoardSetup::default()).unwrap();
    rig.board.activate().unwrap();

    // Outside the joint limits: encoders homed so that the arm reads d = 251 mm.
    let outside = JointEncoders {
        home: JointPositions {
            d: 251.0,
            theta: 0.0,
        },
        ..rig.encoders
    };
    let err = drive_tip_velocity(
        &mut rig.board,
        &outside,
        &mut rig.controller,
        ToolVelocity::from_push(0.0, 1.0),
        DT,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            DriveError::Refused(CartesianError::OutsideJointLimit {
                joint: "prismatic",
                ..
            })
        ),
        "{err}"
    );

    // A word the LM628 cannot hold.
    let err = rig
        .board
        .load_trajectory(Axis::Revolute, Trajectory::velocity(0x4000_0000, true))
        .unwrap_err();
    assert!(err.to_string().contains("0x3FFFFFFF"), "{err}");
    assert_eq!(rig.board.lifecycle(), BoardLifecycle::Active);
}

#[test]
fn lifecycle_refuses_out_of_order_commands() {
    let mut board = SimBoard::new(SimBoardConfig::default()).unwrap();
    assert!(matches!(
        board.activate(),
        Err(BoardError::WrongState { .. })
    ));
    assert!(matches!(
        board.start(AxisSet::BOTH),
        Err(BoardError::WrongState { .. })
    ));
    let bad = BoardSetup {
        watchdog_timeout: f64::NAN,
        ..BoardSetup::default()
    };
    assert!(matches!(
        board.configure(&bad),
        Err(BoardError::BadSetup(_))
    ));
    board.configure(&BoardSetup::default()).unwrap();
    assert_eq!(
        board.read_status(Axis::Revolute).unwrap().0 & Status::MOTOR_OFF,
        Status::MOTOR_OFF
    );
    assert!(matches!(
        board.load_trajectory(Axis::Revolute, Trajectory::velocity(1, true)),
        Err(BoardError::WrongState { .. })
    ));
    board.activate().unwrap();
    assert!(
        !board
            .read_status(Axis::Revolute)
            .unwrap()
            .has(Status::MOTOR_OFF)
    );
    board.deactivate().unwrap();
    assert_eq!(board.lifecycle(), BoardLifecycle::Inactive);
    assert!(
        board
            .read_status(Axis::Prismatic)
            .unwrap()
            .has(Status::MOTOR_OFF)
    );
}

#[test]
fn home_returns_both_axes_to_zero_and_breakpoints_fire() {
    let config = SimBoardConfig {
        initial_counts: [0.0, 0.0],
        ..SimBoardConfig::default()
    };
    let mut board = SimBoard::new(config).unwrap();
    let setup = BoardSetup {
        acceleration: [600, 600],
        ..BoardSetup::default()
    };
    board.configure(&setup).unwrap();
    board.activate().unwrap();
    board
        .set_breakpoint(Axis::Prismatic, Breakpoint::Absolute(3000))
        .unwrap();
    for axis in Axis::ALL {
        board
            .load_trajectory(axis, Trajectory::velocity(1_000_000, true))
            .unwrap();
    }
    board.start(AxisSet::BOTH).unwrap();
    for _ in 0..30 {
        board.advance(0.02);
        board.read_status(Axis::Prismatic).unwrap(); // keep the watchdog fed
    }
    assert!(
        board
            .read_status(Axis::Prismatic)
            .unwrap()
            .has(Status::BREAKPOINT_REACHED)
    );
    assert!(board.read_real_position(Axis::Prismatic).unwrap() > 3000);
    board.stop(AxisSet::BOTH, StopKind::Smooth).unwrap();
    for _ in 0..100 {
        board.advance(0.02);
        board.read_status(Axis::Prismatic).unwrap();
    }
    board.home(AxisSet::BOTH).unwrap();
    // ~35,000 counts back at the listing's home velocity word 100,000 (1.5 counts/sample).
    for _ in 0..500 {
        board.advance(0.02);
        board.read_status(Axis::Prismatic).unwrap();
    }
    for axis in Axis::ALL {
        let p = board.read_real_position(axis).unwrap();
        eprintln!(
            "home: {axis:?} at {p}, status {:#x}",
            board.read_status(axis).unwrap().0
        );
        assert!(p.abs() <= 2, "{axis:?} at {p}");
        assert!(
            board
                .read_status(axis)
                .unwrap()
                .has(Status::TRAJECTORY_COMPLETE)
        );
    }
}

#[test]
fn a_jammed_axis_trips_the_position_error_and_stops_both() {
    let mut rig = rig_at(60.0, 0.0, SingularPolicy::Scale);
    rig.board.jam(Axis::Prismatic, 0.0);
    let mut result = Ok(());
    for _ in 0..300 {
        if let Err(e) = drive_tip_velocity(
            &mut rig.board,
            &rig.encoders,
            &mut rig.controller,
            ToolVelocity::from_push(0.0, 10.0),
            DT,
        ) {
            result = Err(e);
            break;
        }
        rig.board.advance(DT);
    }
    assert!(
        matches!(
            result,
            Err(DriveError::Board(BoardError::Faulted(
                Fault::ExcessivePositionError
            )))
        ),
        "{result:?}"
    );
    for axis in Axis::ALL {
        assert!(rig.board.read_status(axis).unwrap().has(Status::MOTOR_OFF));
    }
}
