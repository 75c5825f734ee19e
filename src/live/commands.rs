//! The operator's commands as a live client sends them: JSON messages on the client-publish
//! channel [`COMMAND_TOPIC`], one command each, mapped to [`LoopCommand`]s.
//!
//! ```json
//! {"command": "pause"}
//! {"command": "resume"}
//! {"command": "target", "x_mm": 30.0, "y_mm": 28.0, "angle_deg": 12.0}
//! {"command": "gains", "k_phi": -10.0, "k_d": -0.1, "k_i": -0.001}
//! {"command": "threshold", "level": 27}
//! {"command": "emergency_stop"}
//! ```
//!
//! Degrees at this edge (the angle), radians inside. Anything else — not JSON, an unknown
//! command or field (serde ignores extra fields on the commands without fields, `pause`
//! and the like: those are obeyed), a number that is not finite, more than [`MAX_COMMAND_BYTES`] — is a
//! [`CommandError`], which the server counts and otherwise ignores.
//!
//! [`command_json`] is the other direction, for a client (`reorient dashboard --attach`):
//! the same wire definitions, serialized.

use serde::{Deserialize, Serialize};

use crate::control::Gains;
use crate::geometry::Pose;
use crate::telemetry::records::LoopCommand;

/// The client channel's topic that carries commands.
pub const COMMAND_TOPIC: &str = "/operator/command";
/// A command is a few dozen bytes; a message longer than this is not one.
pub const MAX_COMMAND_BYTES: usize = 1024;

/// Why a client message is not a command.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    #[error("{0} bytes: a command is at most {MAX_COMMAND_BYTES}")]
    Oversized(usize),
    #[error("not a command: {0}")]
    Malformed(String),
    #[error("`{field}` must be finite, got {value}")]
    NotFinite { field: &'static str, value: f64 },
    /// A loop command the live protocol does not carry (the strategy, the creep
    /// compensation, the emergency stop's reset, quitting).
    #[error(
        "the live protocol carries pause, resume, target, gains, threshold and emergency stop only"
    )]
    NotCarried,
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(tag = "command", rename_all = "snake_case", deny_unknown_fields)]
enum Wire {
    Pause,
    Resume,
    Target {
        x_mm: f64,
        y_mm: f64,
        angle_deg: f64,
    },
    Gains {
        k_phi: f64,
        k_d: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        k_i: Option<f64>,
    },
    Threshold {
        level: u8,
    },
    EmergencyStop,
}

fn finite(field: &'static str, value: f64) -> Result<f64, CommandError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(CommandError::NotFinite { field, value })
    }
}

/// The command in `payload`.
pub fn parse_command(payload: &[u8]) -> Result<LoopCommand, CommandError> {
    if payload.len() > MAX_COMMAND_BYTES {
        return Err(CommandError::Oversized(payload.len()));
    }
    let wire: Wire =
        serde_json::from_slice(payload).map_err(|e| CommandError::Malformed(e.to_string()))?;
    Ok(match wire {
        Wire::Pause => LoopCommand::Pause,
        Wire::Resume => LoopCommand::Resume,
        Wire::Target {
            x_mm,
            y_mm,
            angle_deg,
        } => LoopCommand::SetTarget(Pose::new(
            finite("x_mm", x_mm)?,
            finite("y_mm", y_mm)?,
            finite("angle_deg", angle_deg)?.to_radians(),
        )),
        Wire::Gains { k_phi, k_d, k_i } => LoopCommand::SetGains(Gains {
            k_phi: finite("k_phi", k_phi)?,
            k_d: finite("k_d", k_d)?,
            k_i: k_i.map(|k| finite("k_i", k)).transpose()?,
        }),
        Wire::Threshold { level } => LoopCommand::SetThreshold(level),
        Wire::EmergencyStop => LoopCommand::EmergencyStop,
    })
}

/// The JSON message of `command` on [`COMMAND_TOPIC`], as [`parse_command`] reads it.
pub fn command_json(command: &LoopCommand) -> Result<Vec<u8>, CommandError> {
    let wire = match command {
        LoopCommand::Pause => Wire::Pause,
        LoopCommand::Resume => Wire::Resume,
        LoopCommand::SetTarget(pose) => Wire::Target {
            x_mm: pose.position.x,
            y_mm: pose.position.y,
            angle_deg: pose.angle.to_degrees(),
        },
        LoopCommand::SetGains(g) => Wire::Gains {
            k_phi: g.k_phi,
            k_d: g.k_d,
            k_i: g.k_i,
        },
        LoopCommand::SetThreshold(level) => Wire::Threshold { level: *level },
        LoopCommand::EmergencyStop => Wire::EmergencyStop,
        LoopCommand::SetStrategy(_)
        | LoopCommand::SetCreepCompensation(_)
        | LoopCommand::ResetEmergencyStop
        | LoopCommand::Quit => return Err(CommandError::NotCarried),
    };
    serde_json::to_vec(&wire).map_err(|e| CommandError::Malformed(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_command_maps_to_its_loop_command() {
        assert_eq!(
            parse_command(br#"{"command":"pause"}"#),
            Ok(LoopCommand::Pause)
        );
        assert_eq!(
            parse_command(br#"{"command":"emergency_stop"}"#),
            Ok(LoopCommand::EmergencyStop)
        );
        assert_eq!(
            parse_command(br#"{"command":"threshold","level":40}"#),
            Ok(LoopCommand::SetThreshold(40))
        );
        let Ok(LoopCommand::SetTarget(p)) =
            parse_command(br#"{"command":"target","x_mm":30,"y_mm":28,"angle_deg":90}"#)
        else {
            panic!("a target");
        };
        assert_eq!((p.position.x, p.position.y), (30.0, 28.0));
        assert!((p.angle - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(
            parse_command(br#"{"command":"gains","k_phi":-10,"k_d":-0.1}"#),
            Ok(LoopCommand::SetGains(Gains {
                k_phi: -10.0,
                k_d: -0.1,
                k_i: None
            }))
        );
    }

    #[test]
    fn each_carried_command_reads_back_as_itself() {
        let commands = [
            LoopCommand::Pause,
            LoopCommand::Resume,
            LoopCommand::SetTarget(Pose::new(30.0, 28.0, 0.25)),
            LoopCommand::SetGains(Gains {
                k_phi: -10.0,
                k_d: -0.1,
                k_i: Some(-0.001),
            }),
            LoopCommand::SetGains(Gains {
                k_phi: -8.0,
                k_d: -0.2,
                k_i: None,
            }),
            LoopCommand::SetThreshold(40),
            LoopCommand::EmergencyStop,
        ];
        for command in commands {
            let json = command_json(&command).unwrap();
            match (parse_command(&json).unwrap(), &command) {
                // Degrees on the wire: the angle comes back within rounding.
                (LoopCommand::SetTarget(back), LoopCommand::SetTarget(sent)) => {
                    assert_eq!(back.position, sent.position);
                    assert!((back.angle - sent.angle).abs() < 1e-15);
                }
                (back, sent) => assert_eq!(&back, sent),
            }
        }
        assert_eq!(
            command_json(&LoopCommand::Pause).unwrap(),
            br#"{"command":"pause"}"#
        );
        for not_carried in [LoopCommand::Quit, LoopCommand::ResetEmergencyStop] {
            assert_eq!(command_json(&not_carried), Err(CommandError::NotCarried));
        }
    }

    #[test]
    fn what_is_not_a_command_says_why() {
        for bad in [
            &b"garbage"[..],
            br#"{"command":"self_destruct"}"#,
            br#"{"command":"threshold","level":300}"#,
            br#"{"command":"target","x_mm":1}"#,
            b"",
        ] {
            assert!(
                matches!(parse_command(bad), Err(CommandError::Malformed(_))),
                "{}",
                String::from_utf8_lossy(bad)
            );
        }
        let huge = vec![b' '; MAX_COMMAND_BYTES + 1];
        assert_eq!(
            parse_command(&huge),
            Err(CommandError::Oversized(MAX_COMMAND_BYTES + 1))
        );
    }
}
