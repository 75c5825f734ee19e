#!/usr/bin/env python3
"""Validate every foxglove.* message of a reorient recording against the official
Foxglove JSON schemas vendored in src/record/schemas/ (from @foxglove/schemas; see the
README there), with the `jsonschema` package (Draft 2020-12) and the `mcap` package to
read the file -- neither is reorient's own code.

    python3 scripts/validate_foxglove.py RUN.mcap [--json]

Also checks that the schema each foxglove.* channel declares in the file is the vendored
one, byte for byte as JSON (so the recorder cannot drift from the official schemas).
Prints per schema the number of messages validated; with --json one JSON document
{"schemas": {name: count}, "channels": {topic: schema}, "errors": [...]}. Exits 1 when
a message or a declared schema does not match, 2 on bad arguments.
"""
import json
import pathlib
import sys

import jsonschema
from mcap.reader import make_reader

SCHEMAS = pathlib.Path(__file__).resolve().parent.parent / "src" / "record" / "schemas"
# Errors listed in full before the rest are only counted.
MAX_LISTED = 20


def main(argv):
    if not argv or argv[0].startswith("-"):
        print(__doc__, file=sys.stderr)
        return 2
    path, as_json = argv[0], "--json" in argv[1:]
    official = {}
    for f in sorted(SCHEMAS.glob("foxglove.*.json")):
        schema = json.loads(f.read_text())
        jsonschema.Draft202012Validator.check_schema(schema)
        official[schema["title"]] = jsonschema.Draft202012Validator(schema)
    counts, channels, errors, extra_errors = {}, {}, [], 0

    def fail(text):
        nonlocal extra_errors
        if len(errors) < MAX_LISTED:
            errors.append(text)
        else:
            extra_errors += 1

    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            if schema is None or not schema.name.startswith("foxglove."):
                continue
            name = schema.name
            if channel.topic not in channels:
                channels[channel.topic] = name
                validator = official.get(name)
                if validator is None:
                    fail(f"{channel.topic}: schema {name} is not one of the vendored ones")
                elif json.loads(schema.data) != validator.schema:
                    fail(f"{channel.topic}: the declared {name} differs from the official one")
            validator = official.get(name)
            if validator is None:
                continue
            try:
                value = json.loads(message.data)
            except ValueError as e:
                fail(f"{channel.topic} at {message.log_time} ns: not JSON ({e})")
                continue
            for e in validator.iter_errors(value):
                where = "/".join(str(p) for p in e.absolute_path) or "(top)"
                fail(f"{channel.topic} at {message.log_time} ns: {where}: {e.message}")
            counts[name] = counts.get(name, 0) + 1
    if extra_errors:
        errors.append(f"... and {extra_errors} more")
    if as_json:
        print(json.dumps({"schemas": counts, "channels": channels, "errors": errors}))
    else:
        for name, n in sorted(counts.items()):
            print(f"{name}: {n} messages valid" if not errors else f"{name}: {n} messages")
        for e in errors:
            print(f"error: {e}")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
