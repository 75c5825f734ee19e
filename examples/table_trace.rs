//! Print a table experiment's time history — t, the block's true φ − φ_ss and d, the
//! integral h, the input θ and the corner — every 5 s, with the settings given as
//! `key=value` arguments over the defaults, to read why a run does (not) converge.
//!
//! Run: cargo run --release --example table_trace -- [path=line|arc:RHO]
//!      [gains=K_PHI,K_D,K_I] [duration=S] [zone=MM|inf] [windup=off|conditional]
//!      [delta=MM|mechanics] [place=chord|tangent] [phi0=DEG] [d0=MM] [rails=MM]
//!      [link=MM] [offset=MM] [every=S]

use reorient::control::{AntiWindup, Gains};
use reorient::runtime::table_sim::{
    ArcRails, CONVERGENCE, LawDelta, TablePath, TableSimConfig, run_table_experiment,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = TableSimConfig::default();
    let mut every = 5.0;
    for arg in std::env::args().skip(1) {
        let Some((key, value)) = arg.split_once('=') else {
            return Err(format!("`{arg}`: expected key=value").into());
        };
        match key {
            "path" => {
                config.path = match value.strip_prefix("arc:") {
                    Some(rho) => TablePath::Arc { rho: rho.parse()? },
                    None if value == "line" => TablePath::Line,
                    None => return Err(format!("path `{value}`: line or arc:RHO").into()),
                }
            }
            "gains" => {
                let k: Vec<f64> = value.split(',').map(str::parse).collect::<Result<_, _>>()?;
                config.gains = Gains::from_slice(&k)?;
            }
            "duration" => config.duration = value.parse()?,
            "zone" => config.integrator_zone = value.parse()?,
            "windup" => {
                config.anti_windup = match value {
                    "off" => AntiWindup::Off,
                    "conditional" => AntiWindup::Conditional,
                    _ => return Err(format!("windup `{value}`").into()),
                }
            }
            "delta" => {
                config.law_delta = match value {
                    "mechanics" => LawDelta::Mechanics,
                    _ => LawDelta::Mm(value.parse()?),
                }
            }
            "place" => {
                config.arc_rails = match value {
                    "chord" => ArcRails::Chord,
                    "tangent" => ArcRails::Tangent,
                    _ => return Err(format!("place `{value}`: chord or tangent").into()),
                }
            }
            "phi0" => config.phi0 = value.parse::<f64>()?.to_radians(),
            "d0" => config.d0 = value.parse()?,
            "rails" => config.cartesian.geometry.prismatic.max = value.parse()?,
            "link" => config.cartesian.geometry.link_length = value.parse()?,
            "offset" => config.block.flange_offset_mm = value.parse()?,
            "every" => every = value.parse()?,
            _ => return Err(format!("unknown key `{key}`").into()),
        }
    }
    let run = run_table_experiment(&config)?;
    println!(
        "steady φ {:.3}°, law δ {:.2} mm; t, φ − φ_ss (°), d (mm), h (mm·s), θ (°), corner x, y (mm)",
        run.steady_phi.to_degrees(),
        run.law_delta
    );
    let step = (every / config.control_dt).round().max(1.0) as usize;
    for s in run.samples.iter().step_by(step) {
        println!(
            "{:6.1} {:8.3} {:9.4} {:9.2} {:8.3} {:9.2} {:8.2}",
            s.t,
            run.heading_error(s).to_degrees(),
            s.true_d,
            s.h,
            s.theta.to_degrees(),
            s.contact[0],
            s.contact[1]
        );
    }
    if let Some(reason) = &run.stopped {
        println!("stopped: {reason}");
    }
    println!(
        "within 1 mm and 1° since {:?} s; converged (held {} s): {}; d overshoot {:.2} mm",
        run.within_since(&CONVERGENCE),
        CONVERGENCE.hold_s,
        run.converged(&CONVERGENCE),
        run.d_overshoot()
    );
    Ok(())
}
