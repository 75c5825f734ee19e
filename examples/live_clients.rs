//! Issue 19's benchmark: does serving the telemetry live slow the loop? The real-time
//! pipeline (simulated scanner and board on the wall clock: `reorient run --real-time`)
//! runs the same push with no live server, and with the live server and three clients
//! attached (`reorient dashboard --attach`'s client, `reorient::live::attach`), each
//! subscribed to every channel and decoding every message; and, to tell the server's
//! share from the clients', with the server and no client. The conditions alternate in
//! each round, so a change of the machine's load falls on all alike.
//!
//! Measured from the loop's own telemetry (a subscription of this program, not the
//! loop's status line): the scan rate, frames over the span of their host times; the
//! frame-to-command latency, every control cycle's `latency_s`, pooled over the rounds,
//! median and 99th percentile by nearest rank (computed here). It prints a table with
//! each figure's ratios to the run with no server; the goal (issue 19) is three clients
//! within 5 %.
//!
//! ```text
//! cargo run --release --example live_clients -- [ROUNDS (20)]
//! ```

use std::time::Duration;

use reorient::geometry::Pose;
use reorient::live::{LiveConfig, attach, start};
use reorient::plan::Strategy;
use reorient::runtime::pipeline::{BoardBackend, Pipeline, PipelineConfig, SensorBackend};
use reorient::runtime::scenario::{Scenario, Sensing};
use reorient::scan::sim::SimConfig;
use reorient::telemetry::Telemetry;

/// Clients attached in the loaded condition.
const CLIENTS: usize = 3;
/// What `reorient run` gives its live server (cli/run.rs, `LIVE_CAPACITY`).
const LIVE_CAPACITY: usize = 16384;
/// What `reorient dashboard --attach` subscribes with (cli/dashboard.rs).
const CLIENT_CAPACITY: usize = 1024;

/// An axial push of 6 mm (benches/runtime.rs) at the −x end: about a second of the loop at
/// 100 frames/s.
fn scenario() -> Scenario {
    let array = SimConfig::seeded(7);
    let mut config = Scenario {
        sensing: Sensing::Tactile(array),
        ..Scenario::default()
    };
    config.reorient.strategy = Strategy::OneStep;
    config.target = Pose::new(config.start.position.x + 6.0, config.start.position.y, 0.0);
    config
}

/// What one run's telemetry says.
#[derive(Debug, Default)]
struct Measured {
    frames: usize,
    /// Host time from the first frame to the last (s).
    span_s: f64,
    latencies_s: Vec<f64>,
    /// Records each client received.
    received: Vec<u64>,
    /// Records the server published, and lost by falling behind.
    served: (u64, u64),
    /// Why the push stopped short of its target (a device that timed out on a loaded
    /// machine): the round is left out.
    stopped: Option<String>,
}

fn run_once(clients: Option<usize>) -> Result<Measured, String> {
    let config = scenario();
    let Sensing::Tactile(array) = config.sensing.clone() else {
        return Err("the scenario senses through the array".into());
    };
    let mut pipeline = Pipeline::new(PipelineConfig::of_sim(
        &config,
        SensorBackend::Sim(array),
        BoardBackend::Sim,
    ))
    .map_err(|e| e.to_string())?;
    let ours = pipeline.telemetry.subscribe(1 << 20);
    let mut server = None;
    let mut drains = Vec::new();
    if let Some(clients) = clients {
        let live = start(
            LiveConfig::new("127.0.0.1:0".parse().map_err(|e| format!("{e}"))?),
            pipeline.telemetry.subscribe(LIVE_CAPACITY),
        )
        .map_err(|e| e.to_string())?;
        let url = format!("ws://{}", live.addr());
        for _ in 0..clients {
            let (handle, telemetry) = attach(&url, CLIENT_CAPACITY).map_err(|e| e.to_string())?;
            // A client takes every record as the dashboard does, until the stream ends.
            drains.push(std::thread::spawn(move || {
                // The whole subscription, not only its receiver: the bus forgets a
                // subscription whose drop counter has no holder left.
                let telemetry = telemetry;
                let mut n = 0u64;
                while telemetry.receiver.recv().is_ok() {
                    n += 1;
                }
                drop(handle);
                n
            }));
        }
        if clients > 0 && !live.wait_for_client(Duration::from_secs(30)) {
            return Err("no client subscribed within 30 s".into());
        }
        // The others subscribe in the same few milliseconds.
        std::thread::sleep(Duration::from_millis(300));
        server = Some(live);
    }
    let handle = pipeline.start().map_err(|e| e.to_string())?;
    let summary = handle.wait().map_err(|e| e.to_string())?;
    let mut measured = Measured::default();
    if !summary.reached {
        measured.stopped = Some(format!("{:?}", summary.stop_reason));
    }
    let mut first_t = None;
    let mut last_t = 0.0;
    for record in ours.receiver.try_iter() {
        match record {
            Telemetry::Frame(f) => {
                measured.frames += 1;
                first_t.get_or_insert(f.t);
                last_t = f.t;
            }
            Telemetry::Cycle(c) => measured.latencies_s.extend(c.latency_s),
            _ => {}
        }
    }
    measured.span_s = last_t - first_t.unwrap_or(last_t);
    if let Some(live) = server {
        // The loop has ended: the server closes now, the clients see it go.
        let served = live.finish().map_err(|e| e.to_string())?;
        measured.served = (served.records, served.dropped);
        for drain in drains {
            measured
                .received
                .push(drain.join().map_err(|_| "a client panicked")?);
        }
    }
    Ok(measured)
}

/// Median and 99th percentile by nearest rank.
fn median_p99(values: &mut [f64]) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let rank =
        |p: f64| values[((p * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1];
    Some((rank(0.5), rank(0.99)))
}

/// The figures of a condition, pooled over its rounds.
struct Pooled {
    rate_hz: f64,
    median_ms: f64,
    p99_ms: f64,
    cycles: usize,
}

fn pool(runs: &[Measured]) -> Result<Pooled, String> {
    let frames: usize = runs.iter().map(|m| m.frames.saturating_sub(1)).sum();
    let span: f64 = runs.iter().map(|m| m.span_s).sum();
    let mut latencies: Vec<f64> = runs.iter().flat_map(|m| m.latencies_s.clone()).collect();
    let cycles = latencies.len();
    let (median, p99) = median_p99(&mut latencies).ok_or("no latency was measured")?;
    Ok(Pooled {
        rate_hz: frames as f64 / span,
        median_ms: median * 1e3,
        p99_ms: p99 * 1e3,
        cycles,
    })
}

/// The conditions, in the order each round runs them: no live server; the server with no
/// client (its encoding alone); the server and [`CLIENTS`] clients.
const CONDITIONS: [(&str, Option<usize>); 3] = [
    ("no server", None),
    ("server, no client", Some(0)),
    ("server, 3 clients", Some(CLIENTS)),
];

fn main() -> Result<(), String> {
    let rounds: usize = match std::env::args().nth(1) {
        Some(text) => text.parse().map_err(|e| format!("ROUNDS `{text}`: {e}"))?,
        None => 20,
    };
    let mut kept: Vec<Vec<Measured>> = CONDITIONS.iter().map(|_| Vec::new()).collect();
    let mut left_out = 0;
    for round in 1..=rounds {
        let mut runs = Vec::new();
        for (_, clients) in CONDITIONS {
            runs.push(run_once(clients)?);
        }
        if let Some(why) = runs.iter().find_map(|m| m.stopped.as_ref()) {
            eprintln!("round {round}: left out, a push stopped short: {why}");
            left_out += 1;
            continue;
        }
        let loaded = &runs[2];
        eprintln!(
            "round {round}: frames {:?}; with {CLIENTS} clients the server published {} records \
             ({} dropped), the clients received {:?}",
            runs.iter().map(|m| m.frames).collect::<Vec<_>>(),
            loaded.served.0,
            loaded.served.1,
            loaded.received
        );
        for (all, m) in kept.iter_mut().zip(runs) {
            all.push(m);
        }
    }
    let pooled: Vec<Pooled> = kept
        .iter()
        .map(|runs| pool(runs))
        .collect::<Result<_, _>>()?;
    if left_out > 0 {
        println!("({left_out} of {rounds} rounds left out: a push stopped short)\n");
    }
    let n = rounds - left_out;
    let names: Vec<&str> = CONDITIONS.iter().map(|(name, _)| *name).collect();
    println!(
        "| {n} rounds each | {} | ratio to no server |",
        names.join(" | ")
    );
    println!("|---|---|---|---|---|");
    let row = |what: &str, value: &dyn Fn(&Pooled) -> f64, digits: usize| {
        let values: Vec<String> = pooled
            .iter()
            .map(|p| format!("{:.digits$}", value(p)))
            .collect();
        let ratios: Vec<String> = pooled[1..]
            .iter()
            .map(|p| format!("{:.3}", value(p) / value(&pooled[0])))
            .collect();
        println!(
            "| {what} | {} | {} |",
            values.join(" | "),
            ratios.join(", ")
        );
    };
    row("scan rate (frames/s)", &|p| p.rate_hz, 2);
    row("latency median (ms)", &|p| p.median_ms, 3);
    row("latency p99 (ms)", &|p| p.p99_ms, 3);
    let cycles: Vec<String> = pooled.iter().map(|p| p.cycles.to_string()).collect();
    println!("| control cycles | {} | |", cycles.join(" | "));
    Ok(())
}
