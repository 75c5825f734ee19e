//! The client of `reorient dashboard --attach` (src/live/attach.rs, src/live/client.rs)
//! in this process: against the real live server on a port of the system's choosing —
//! a simulated run's records arrive decoded and equal to what its bus published,
//! commands reach a server started with --live-commands and are refused here without
//! it, a server that ends is a disconnection with the reason — and against servers
//! written here with tungstenite's server side, which misbehave on purpose: connection
//! refused, not a WebSocket server, the wrong subprotocol, messages that are not of the
//! protocol (counted and skipped).

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use reorient::geometry::Pose;
use reorient::live::{ClientError, Link, LiveConfig, attach, start};
use reorient::runtime::lockstep::PegSim;
use reorient::telemetry::records::StatusRecord;
use reorient::telemetry::{LoopCommand, Telemetry, TelemetrySubscriber};
use serde_json::json;
use tungstenite::http::HeaderValue;
use tungstenite::{Message, WebSocket};

const WAIT: Duration = Duration::from_secs(30);

/// The raw-level axial push the dashboard and live tests share.
fn sim() -> PegSim {
    crate::common::raw_axial_push_sim()
}

/// Up to `n` records, waiting at most [`WAIT`] in all.
fn take(telemetry: &TelemetrySubscriber<Telemetry>, n: usize) -> Vec<Telemetry> {
    let until = Instant::now() + WAIT;
    let mut got = Vec::new();
    while got.len() < n && Instant::now() < until {
        if let Ok(r) = telemetry.receiver.recv_timeout(Duration::from_millis(100)) {
            got.push(r);
        }
    }
    got
}

fn wait_until(what: &str, done: impl Fn() -> bool) {
    let until = Instant::now() + WAIT;
    while !done() {
        assert!(Instant::now() < until, "no {what} within {WAIT:?}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn the_records_a_run_publishes_arrive_through_the_live_server_decoded_and_equal() {
    let mut sim = sim();
    let config = LiveConfig::new("127.0.0.1:0".parse().unwrap());
    let server = start(config, sim.telemetry.subscribe(1 << 16)).unwrap();
    let url = format!("ws://{}", server.addr());
    let (client, telemetry) = attach(&url, 1 << 16).unwrap();
    // The server has no history: the run starts once the client has subscribed.
    assert!(server.wait_for_client(WAIT));
    let published = sim.telemetry.subscribe(1 << 20);
    for _ in 0..150 {
        if sim.cycle().is_some() {
            break;
        }
    }
    let expected: Vec<Telemetry> = published.receiver.try_iter().collect();
    assert!(
        expected
            .iter()
            .any(|r| matches!(r, Telemetry::Frame(f) if f.raw.is_some()))
            && expected.iter().any(|r| matches!(r, Telemetry::Cycle(_))),
        "the run published frames with raw levels and cycles"
    );
    let got = take(&telemetry, expected.len());
    // In the order published, every field equal (floats round-trip exactly through JSON).
    assert_eq!(got.len(), expected.len());
    assert_eq!(got, expected);
    assert!(matches!(
        client.link(),
        Link::Attached {
            commands: false,
            ..
        }
    ));
    let counters = client.counters();
    assert_eq!(
        counters.ignored.load(std::sync::atomic::Ordering::Relaxed),
        0
    );
    drop(client);
    drop(sim);
    server.wait().unwrap();
}

#[test]
fn commands_reach_a_server_with_live_commands_and_are_refused_here_without() {
    for accept in [true, false] {
        let mut bus = reorient::telemetry::TelemetryBus::<Telemetry>::new();
        let config = LiveConfig {
            accept_commands: accept,
            ..LiveConfig::new("127.0.0.1:0".parse().unwrap())
        };
        let server = start(config, bus.subscribe(16)).unwrap();
        let url = format!("ws://{}", server.addr());
        let (client, _telemetry) = attach(&url, 16).unwrap();
        let target = Pose::new(30.0, 28.0, 12f64.to_radians());
        let sent: Vec<Result<(), String>> = [LoopCommand::Pause, LoopCommand::SetTarget(target)]
            .iter()
            .map(|c| client.send(c))
            .collect();
        if accept {
            assert_eq!(sent, [Ok(()), Ok(())]);
            let got = |_| server.commands().recv_timeout(WAIT).unwrap();
            assert_eq!(got(0), LoopCommand::Pause);
            let LoopCommand::SetTarget(p) = got(1) else {
                panic!("a target");
            };
            assert_eq!((p.position.x, p.position.y), (30.0, 28.0));
            assert!((p.angle - target.angle).abs() < 1e-12, "{}", p.angle);
            // A command the protocol does not carry is refused here, with the reason.
            let reset = client.send(&LoopCommand::ResetEmergencyStop).unwrap_err();
            assert!(reset.contains("carries pause, resume"), "{reset}");
        } else {
            for s in &sent {
                let why = s.as_ref().unwrap_err();
                assert_eq!(
                    why,
                    &format!(
                        "the server at {url} does not accept commands: start it with \
                         --live-commands"
                    )
                );
            }
            // Nothing was sent: the server counted no client message at all.
            std::thread::sleep(Duration::from_millis(300));
        }
        drop(client);
        drop(bus);
        let summary = server.wait().unwrap();
        let obeyed = if accept { 2 } else { 0 };
        assert_eq!(
            (
                summary.commands_obeyed,
                summary.commands_refused,
                summary.malformed,
                summary.unknown
            ),
            (obeyed, 0, 0, 0),
            "accept {accept}"
        );
    }
}

#[test]
fn a_server_that_ends_is_a_disconnection_with_the_reason() {
    let mut bus = reorient::telemetry::TelemetryBus::<Telemetry>::new();
    let server = start(
        LiveConfig::new("127.0.0.1:0".parse().unwrap()),
        bus.subscribe(16),
    )
    .unwrap();
    let addr = server.addr();
    let (client, telemetry) = attach(&format!("ws://{addr}"), 16).unwrap();
    server.finish().unwrap();
    wait_until("disconnection", || {
        matches!(client.link(), Link::Disconnected(_))
    });
    let Link::Disconnected(why) = client.link() else {
        unreachable!()
    };
    assert!(
        why.starts_with(&format!("the server at {addr} closed the connection")),
        "{why}"
    );
    // The stream ends with the connection: the dashboard sees its bus go.
    assert!(matches!(
        telemetry.receiver.recv_timeout(WAIT),
        Err(crossbeam_channel::RecvTimeoutError::Disconnected)
    ));
    let after = client.send(&LoopCommand::Pause).unwrap_err();
    assert!(after.starts_with("disconnected: "), "{after}");
    drop(bus);
}

/// A port nothing listens on (bound, then released).
fn closed_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A one-connection TCP server running `serve` on what it accepts; its address.
fn serve_once(serve: impl FnOnce(TcpStream) + Send + 'static) -> (String, JoinHandle<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap().to_string();
    let join = std::thread::spawn(move || {
        if let Ok((stream, _)) = listener.accept() {
            serve(stream);
        }
    });
    (addr, join)
}

/// A WebSocket server answering the handshake with `subprotocol` (none: no header), then
/// running `script`.
fn websocket_once(
    subprotocol: Option<&'static str>,
    script: impl FnOnce(&mut WebSocket<TcpStream>) + Send + 'static,
) -> (String, JoinHandle<()>) {
    serve_once(move |stream| {
        let answer = |_: &tungstenite::handshake::server::Request,
                      mut response: tungstenite::handshake::server::Response| {
            if let Some(p) = subprotocol {
                response
                    .headers_mut()
                    .insert("Sec-WebSocket-Protocol", HeaderValue::from_static(p));
            }
            Ok(response)
        };
        if let Ok(mut socket) = tungstenite::accept_hdr(stream, answer) {
            script(&mut socket);
        }
    })
}

#[test]
fn refused_not_a_websocket_server_and_the_wrong_subprotocol_are_told_apart() {
    let port = closed_port();
    let refused = attach(&format!("ws://127.0.0.1:{port}"), 16).err();
    assert!(
        matches!(&refused, Some(ClientError::Unreachable { reason, .. })
            if reason.starts_with("connection refused")),
        "{refused:?}"
    );

    let (addr, join) = serve_once(|mut stream| {
        let mut request = [0u8; 1024];
        let _ = stream.read(&mut request);
        let _ = stream.write_all(b"HTTP/1.1 200 OK\r\nContent-Length: 5\r\n\r\nhello");
    });
    let http = attach(&format!("ws://{addr}"), 16).err();
    assert!(
        matches!(&http, Some(ClientError::NotFoxglove { reason, .. }) if reason.contains("200")),
        "{http:?}"
    );
    join.join().unwrap();

    for (answer, words) in [
        (Some("foxglove.websocket.v1"), "foxglove.sdk.v1"),
        (None, "foxglove.sdk.v1"),
    ] {
        let (addr, join) = websocket_once(answer, |_| {});
        let wrong = attach(&format!("ws://{addr}"), 16).err();
        assert!(
            matches!(&wrong, Some(e @ ClientError::Subprotocol { .. }) if e.to_string().contains(words)),
            "{answer:?}: {wrong:?}"
        );
        join.join().unwrap();
    }

    // The subprotocol, but a first message that is not the protocol's serverInfo.
    let (addr, join) = websocket_once(Some("foxglove.sdk.v1"), |socket| {
        let _ = socket.send(Message::text("hello"));
        let _ = socket.close(None);
    });
    let garbage = attach(&format!("ws://{addr}"), 16).err();
    assert!(
        matches!(&garbage, Some(ClientError::NotFoxglove { reason, .. }) if reason.starts_with("its first message")),
        "{garbage:?}"
    );
    join.join().unwrap();

    for bad in [
        "http://127.0.0.1:1",
        "ws://127.0.0.1",
        "wss://127.0.0.1:1",
        "not a url",
    ] {
        let e = attach(bad, 16).err();
        assert!(
            matches!(e, Some(ClientError::BadUrl { .. })),
            "{bad}: {e:?}"
        );
    }
}

/// Message data as a server sends it: opcode 1, subscription, log time, payload.
fn message_data(subscription: u32, log_time_ns: u64, payload: &[u8]) -> Message {
    let mut bytes = vec![0x01];
    bytes.extend_from_slice(&subscription.to_le_bytes());
    bytes.extend_from_slice(&log_time_ns.to_le_bytes());
    bytes.extend_from_slice(payload);
    Message::binary(bytes)
}

fn status(t: f64) -> StatusRecord {
    StatusRecord {
        t,
        scanner: "sim: active".into(),
        board: "sim: active".into(),
        frames: 10,
        scan_rate_hz: 100.0,
        latency_median_s: Some(0.002),
        latency_p99_s: None,
        dropped_frames: 0,
        lost_frames: 0,
        paused: true,
        telemetry_dropped: 0,
    }
}

#[test]
fn messages_that_are_not_the_protocols_are_counted_and_skipped() {
    let record = status(1.5);
    let payload = serde_json::to_vec(&record).unwrap();
    let (addr, join) = websocket_once(Some("foxglove.sdk.v1"), move |socket| {
        let info = json!({"op": "serverInfo", "name": "fake", "capabilities": [],
            "supportedEncodings": ["json"], "metadata": {}, "sessionId": "1"});
        let advertise = json!({"op": "advertise", "channels": [
            {"id": 5, "topic": "/status", "encoding": "json", "schemaName": "reorient.Status",
             "schemaEncoding": "jsonschema", "schema": "{}"},
            {"id": 6, "topic": "/elsewhere", "encoding": "json", "schemaName": "x.Y",
             "schemaEncoding": "jsonschema", "schema": "{}"}]});
        socket.send(Message::text(info.to_string())).unwrap();
        socket.send(Message::text(advertise.to_string())).unwrap();
        // The client's subscription to /status, and only to it.
        let subscription = loop {
            let Message::Text(text) = socket.read().unwrap() else {
                continue;
            };
            let v: serde_json::Value = serde_json::from_str(text.as_str()).unwrap();
            if v["op"] == "subscribe" {
                let subs = v["subscriptions"].as_array().unwrap();
                assert_eq!(subs.len(), 1, "{v}");
                assert_eq!(subs[0]["channelId"], 5);
                break subs[0]["id"].as_u64().unwrap() as u32;
            }
        };
        for bad in [
            Message::text("garbage"),
            Message::text(r#"{"op":"time","timestamp":1}"#),
            Message::binary(vec![0x01, 1, 2]),
            message_data(subscription + 99, 1, &payload),
            message_data(subscription, 1, b"{\"t\": \"not a status\"}"),
        ] {
            socket.send(bad).unwrap();
        }
        socket
            .send(message_data(subscription, 1_500_000_000, &payload))
            .unwrap();
        // Stay until the client has taken it all and leaves.
        while socket.read().is_ok() {}
    });
    let (client, telemetry) = attach(&format!("ws://{addr}"), 16).unwrap();
    let got = take(&telemetry, 1);
    assert_eq!(got, [Telemetry::Status(record)]);
    let c = client.counters();
    let load = |a: &std::sync::atomic::AtomicU64| a.load(std::sync::atomic::Ordering::Relaxed);
    assert_eq!((load(&c.ignored), load(&c.records)), (5, 1));
    // The fake server advertises no clientPublish: commands are refused here.
    assert!(matches!(
        client.link(),
        Link::Attached {
            commands: false,
            ..
        }
    ));
    drop(client);
    join.join().unwrap();
}
