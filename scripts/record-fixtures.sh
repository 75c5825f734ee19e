#!/usr/bin/env bash
# Regenerate the recorded sessions of fixtures/ (fixtures/README.md). Every session runs
# on the virtual clock with fixed seeds and the files hold no wall-clock time, so a run
# on unchanged code gives byte-identical files (`git diff --stat fixtures/` stays empty).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo run --quiet --example record_fixtures -- fixtures --force
