#!/usr/bin/env bash
# Re-vendor the official Foxglove JSON schemas the recorder and the live server embed
# (src/record/schemas/) from the npm package @foxglove/schemas. Needs npm and node.
# Usage: scripts/vendor_foxglove_schemas.sh [VERSION]   (default 2.1.0)
set -euo pipefail
version="${1:-2.1.0}"
out="$(cd "$(dirname "$0")/.." && pwd)/src/record/schemas"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm pack --silent "@foxglove/schemas@$version" >/dev/null
tar xzf "foxglove-schemas-$version.tgz"
OUT="$out" node -e '
const s = require("./package/jsonschema.js");
for (const n of ["RawImage", "ImageAnnotations", "FrameTransform", "SceneUpdate"]) {
  require("fs").writeFileSync(`${process.env.OUT}/foxglove.${n}.json`, JSON.stringify(s[n], null, 2) + "\n");
}'
echo "vendored @foxglove/schemas@$version into $out"
