//! The states panel: φ, d, h and θ (with a saturation marker), V0, the gains, the plan
//! segment and its progress, the pose confidence and which estimate is used.

use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Widget};

use super::app::App;
use super::words::{command_words, pose_words};
use crate::telemetry::LoopCommand;
use crate::telemetry::records::pose_array;
use crate::telemetry::records::{CycleRecord, PoseRecord};

/// The panel's lines.
pub fn state_lines(app: &App) -> Vec<Line<'static>> {
    let shown = app.shown();
    let mut lines = match &shown.cycle {
        Some(c) => cycle_lines(c),
        None => vec![Line::from("no control cycle yet")],
    };
    lines.push(Line::from(""));
    lines.extend(pose_lines(shown.pose.as_ref()));
    lines.push(Line::from(""));
    if let Some(plan) = &shown.plan {
        lines.push(Line::from(format!(
            "strategy {} ({})",
            plan.strategy, plan.branch
        )));
    }
    lines.extend(asked_lines(app));
    if let Some(t) = app.target() {
        let moving = if app.moving_target.is_some() {
            "  [Enter sends]"
        } else {
            ""
        };
        lines.push(Line::from(format!(
            "target   {:.1}, {:.1} mm, {:.1}°{moving}",
            t[0],
            t[1],
            t[2].to_degrees()
        )));
    }
    // The peg's centre and axis as the loop estimates them, beside the simulation's truth.
    let estimate = shown.cycle.as_ref().map(|c| c.pose);
    if let Some(e) = estimate {
        lines.push(Line::from(format!("peg est. {}", pose_words(e))));
    }
    if let Some(truth) = &shown.truth {
        let error = estimate.map_or(String::new(), |e| {
            format!(
                " (est. off {:.2} mm, {:.2}°)",
                (e[0] - truth.pose[0]).hypot(e[1] - truth.pose[1]),
                (e[2] - truth.pose[2]).to_degrees()
            )
        });
        lines.push(Line::from(format!(
            "truth    {}{error}",
            pose_words(truth.pose)
        )));
    }
    lines
}

fn cycle_lines(c: &CycleRecord) -> Vec<Line<'static>> {
    let saturated = if c.saturated {
        Span::styled(
            " SAT",
            Style::default().fg(Color::Red).add_modifier(Modifier::BOLD),
        )
    } else {
        Span::raw("")
    };
    let done = (c.progress.clamp(0.0, 1.0) * 10.0).round() as usize;
    vec![
        Line::from(format!(
            "φ  {:>8.2}°   d {:>7.2} mm",
            c.phi.to_degrees(),
            c.d
        )),
        Line::from(format!("h  {:>8.2} mm·s", c.h)),
        Line::from(vec![
            Span::raw(format!("θ  {:>8.2}°", c.theta.to_degrees())),
            saturated,
        ]),
        Line::from(format!("V0 {:>8.2} mm/s", c.v0)),
        Line::from(format!(
            "gains kφ {:.3} kd {:.3} ki {:.4}",
            c.gains[0], c.gains[1], c.gains[2]
        )),
        Line::from(format!(
            "segment {}/{} [{}{}] {:>3.0}%",
            c.segment + 1,
            c.segments,
            "█".repeat(done),
            "·".repeat(10 - done),
            100.0 * c.progress.clamp(0.0, 1.0)
        )),
    ]
}

fn pose_lines(pose: Option<&PoseRecord>) -> Vec<Line<'static>> {
    match pose {
        Some(PoseRecord { pose: Some(p), .. }) => vec![
            Line::from(format!(
                "centroid {:.1}, {:.1} mm, axis {:.1}° (the patch's)",
                p.centre_mm[0],
                p.centre_mm[1],
                p.angle_rad.to_degrees()
            )),
            Line::from(format!(
                "confidence {:.2}  source {}{}",
                p.confidence,
                p.source,
                if p.clipped { " (clipped)" } else { "" }
            )),
        ],
        Some(PoseRecord {
            no_pose: Some(why), ..
        }) => vec![Line::from(format!("no pose: {why}"))],
        _ => vec![Line::from("no pose yet")],
    }
}

/// The commands sent and not yet in force, each under the line of what is in force.
fn asked_lines(app: &App) -> Vec<Line<'static>> {
    let waiting = Style::default().fg(Color::Yellow);
    app.notices
        .pending
        .iter()
        .filter_map(|a| match &a.command {
            LoopCommand::SetTarget(p) => Some(format!(
                "asked    target {} (waiting for a plan)",
                pose_words(pose_array(p))
            )),
            LoopCommand::SetStrategy(s) => Some(format!(
                "asked    strategy {} (from the next plan)",
                s.name()
            )),
            LoopCommand::SetGains(_) => Some(format!(
                "asked    {} (waiting for a cycle)",
                command_words(&a.command)
            )),
            _ => None,
        })
        .map(|text| Line::from(Span::styled(text, waiting)))
        .collect()
}

/// The panel widget.
pub fn states_panel(app: &App) -> impl Widget {
    Paragraph::new(state_lines(app)).block(Block::bordered().title(" states "))
}
