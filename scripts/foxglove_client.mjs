#!/usr/bin/env node
// A Foxglove WebSocket client for tests/live_server.rs, on code nobody on reorient wrote:
// @foxglove/ws-protocol's FoxgloveClient over the `ws` package (installed by
// `npm ci --prefix scripts/node`, as .ci/run does).
//
//   node scripts/foxglove_client.mjs ws://127.0.0.1:8765 [--until-stopped] [--timeout S]
//   node scripts/foxglove_client.mjs ws://127.0.0.1:8765 --abuse
//
// Default mode: subscribes to every channel the server advertises and counts the
// messages of each; with --until-stopped it ends 1 s after the first message on
// /supervisor/stopped (the run's last record), otherwise when the server closes. Prints
// one JSON document: {"subprotocol", "channels": {topic: schema}, "counts": {topic: n},
// "first": {topic: {"log_time_ns", "message"}}, "errors": [...]}; exit 1 on errors.
//
// --abuse: what a hostile or broken client does: garbage text and binary frames, a
// message on an unadvertised channel, then as a client channel /operator/command a
// well-formed pause, a malformed command, an oversized one and a message on another
// client topic, then a 20 MiB frame, and it disconnects without a close handshake.
// Prints {"sent": [...]} once done.
//
// The crate's server speaks `foxglove.sdk.v1` (and v1.1); FoxgloveClient's own constant
// is the older `foxglove.websocket.v1`, which the server refuses, so the subprotocol is
// given to `ws` here.
import { createRequire } from "node:module";
const require = createRequire(new URL("./node/package.json", import.meta.url));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const SUBPROTOCOL = "foxglove.sdk.v1";
const args = process.argv.slice(2);
const url = args[0];
if (!url || url.startsWith("-")) {
  console.error("usage: foxglove_client.mjs ws://HOST:PORT [--until-stopped] [--timeout S] [--abuse]");
  process.exit(2);
}
const untilStopped = args.includes("--until-stopped");
const abuse = args.includes("--abuse");
const timeoutAt = args.indexOf("--timeout");
const timeoutS = timeoutAt >= 0 ? Number(args[timeoutAt + 1]) : 120;

const ws = new WebSocket(url, [SUBPROTOCOL]);

if (abuse) {
  const sent = [];
  ws.binaryType = "arraybuffer";
  ws.on("error", (e) => sent.push(`error: ${e.message}`));
  ws.on("open", () => {
    const client = new FoxgloveClient({ ws });
    void client; // FoxgloveClient takes over the socket's handlers
    ws.send("this is not json {{{");
    sent.push("garbage text");
    ws.send(JSON.stringify({ op: "no_such_op", x: 1 }));
    sent.push("unknown op");
    ws.send(Buffer.from([0x01, 0xff, 0xff, 0xff, 0xff, 1, 2, 3]));
    sent.push("binary message on an unadvertised channel");
    ws.send(Buffer.from([0x7e, 0, 1, 2]));
    sent.push("binary garbage");
    const command = client.advertise({ topic: "/operator/command", encoding: "json", schemaName: "reorient.Command" });
    const other = client.advertise({ topic: "/somewhere/else", encoding: "json", schemaName: "x" });
    const enc = new TextEncoder();
    client.sendMessage(command, enc.encode(JSON.stringify({ command: "pause" })));
    sent.push("pause");
    client.sendMessage(command, enc.encode("{\"command\":\"self_destruct\"}"));
    sent.push("malformed command");
    client.sendMessage(command, enc.encode(JSON.stringify({ command: "pause", pad: "x".repeat(4096) })));
    sent.push("oversized command");
    client.sendMessage(other, enc.encode("{}"));
    sent.push("message on an unknown client topic");
    // Let those arrive before the frame that ends the connection.
    setTimeout(() => {
      ws.send(Buffer.alloc(20 * 1024 * 1024, 0x41));
      sent.push("20 MiB frame");
      setTimeout(() => {
        ws.terminate();
        sent.push("terminated");
        console.log(JSON.stringify({ sent }));
        process.exit(0);
      }, 300);
    }, 300);
  });
} else {
  const client = new FoxgloveClient({ ws });
  const channels = new Map(); // channel id -> {topic, schemaName}
  const subscriptions = new Map(); // subscription id -> topic
  const counts = {};
  const first = {};
  const errors = [];
  let stoppedTimer = null;
  const done = (code) => {
    const out = {
      subprotocol: ws.protocol,
      channels: Object.fromEntries([...channels.values()].map((c) => [c.topic, c.schemaName])),
      counts,
      first,
      errors,
    };
    console.log(JSON.stringify(out));
    try {
      client.close();
    } catch {}
    process.exit(code);
  };
  setTimeout(() => {
    errors.push(`timed out after ${timeoutS} s`);
    done(1);
  }, timeoutS * 1000);
  client.on("error", (e) => errors.push(String(e && e.message ? e.message : e)));
  client.on("advertise", (list) => {
    for (const c of list) {
      channels.set(c.id, c);
      counts[c.topic] ??= 0;
      subscriptions.set(client.subscribe(c.id), c.topic);
    }
  });
  const decoder = new TextDecoder();
  client.on("message", ({ subscriptionId, timestamp, data }) => {
    const topic = subscriptions.get(subscriptionId);
    if (topic === undefined) {
      errors.push(`a message on unknown subscription ${subscriptionId}`);
      return;
    }
    counts[topic] += 1;
    if (!(topic in first)) {
      const text = decoder.decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
      try {
        first[topic] = { log_time_ns: timestamp.toString(), message: JSON.parse(text) };
      } catch (e) {
        errors.push(`${topic}: not JSON (${e.message})`);
      }
    }
    if (untilStopped && topic === "/supervisor/stopped" && stoppedTimer === null) {
      stoppedTimer = setTimeout(() => done(errors.length ? 1 : 0), 1000);
    }
  });
  client.on("close", () => {
    if (stoppedTimer === null) done(errors.length ? 1 : 0);
  });
}
