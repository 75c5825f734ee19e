#!/usr/bin/env python3
"""An independent reader of reorient recordings, on the `mcap` Python package
(pip install mcap): lists the channels with their schema names and message counts, and
decodes every message as JSON (the base64 pixels of the RawImage channels too).

    python3 scripts/read_mcap.py fixtures/peg-straight.mcap [--json]

With --json it prints one JSON document: channels, metadata, and per topic the number of
messages, the first message's keys and the first and last log times. It exits 1 when a
message does not decode or an image's data does not fit its width, height and step.
"""
import base64
import json
import sys

from mcap.reader import make_reader


def main(argv):
    if not argv or argv[0].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    path, as_json = argv[0], "--json" in argv[1:]
    topics = {}
    errors = []
    with open(path, "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        channels = {
            c.id: (c.topic, summary.schemas[c.schema_id].name if c.schema_id else "")
            for c in summary.channels.values()
        }
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages():
            entry = topics.setdefault(
                channel.topic,
                {"schema": schema.name if schema else "", "messages": 0, "keys": None,
                 "first_ns": message.log_time, "last_ns": message.log_time},
            )
            entry["messages"] += 1
            entry["last_ns"] = message.log_time
            try:
                value = json.loads(message.data)
            except ValueError as e:
                errors.append(f"{channel.topic} at {message.log_time} ns: not JSON ({e})")
                continue
            if entry["keys"] is None:
                entry["keys"] = sorted(value)
            if schema and schema.name == "foxglove.RawImage":
                pixels = base64.b64decode(value["data"])
                if len(pixels) != value["step"] * value["height"] or value["step"] < value["width"]:
                    errors.append(f"{channel.topic} at {message.log_time} ns: "
                                  f"{len(pixels)} bytes for {value['width']}x{value['height']}")
    doc = {
        "library": header.library,
        "profile": header.profile,
        "channels": [{"topic": t, "schema": s} for t, s in sorted(channels.values())],
        "metadata": metadata,
        "topics": topics,
        "errors": errors,
    }
    if as_json:
        print(json.dumps(doc))
    else:
        print(f"{path}: written by {header.library} (profile {header.profile!r})")
        for topic, schema in sorted(channels.values()):
            n = topics.get(topic, {}).get("messages", 0)
            print(f"  {topic:<24} {schema:<28} {n:>7} messages")
        print(f"metadata: {', '.join(sorted(metadata))}")
        for e in errors:
            print(f"error: {e}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
