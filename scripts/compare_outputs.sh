#!/usr/bin/env bash
# Runs the same commands with two builds of `reorient` and reports every output that
# differs: the check that a restructuring changed no behaviour (stdout, exit status).
# usage: scripts/compare_outputs.sh BEFORE_BIN AFTER_BIN
# (e.g. a release build of the commit before the change, and one of HEAD).
set -u
before=$1 after=$2
cd "$(dirname "$0")/.."
commands=(
  "replay fixtures/peg-arc.mcap --headless --json"
  "replay fixtures/peg-straight.mcap --headless --json"
  "replay fixtures/peg-3step.mcap --headless --json"
  "replay fixtures/table-line.mcap --headless --json"
  "replay fixtures/table-curve.mcap --headless --json"
  "replay fixtures/creep-hold.mcap --headless --json"
  "replay fixtures/peg-arc.mcap --reprocess --json"
  "replay fixtures/peg-straight.mcap --reprocess --json"
  "replay fixtures/peg-3step.mcap --reprocess --json"
  "scan --sensor replay:fixtures/peg-arc.mcap --fast --json"
  "locus --shape rect:50,50 --contact -25,-25 --json"
  "locus --shape rect:50,50 --contact -25,-25 --sliding --mu 0.3 --json"
  "poles --model line --v0 10 --delta 35 --gains=-10,-0.1 --json"
  "poles --model curve --v0 10 --delta 35 --rho 200 --gains=-10,-0.1,-0.001 --json"
  "place --model line --v0 10 --delta 35 --poles=-1+1i,-1-1i --json"
  "simulate line --gains=-10,-0.1 --json"
  "plan --from 27.94,27.94,0 --to 32.94,26.94,12 --json"
  "plan --from 27.94,27.94,0 --to 31.94,27.94,0 --strategy one-step --json"
  "arm fk --d 120 --theta 20 --json"
  "run --headless --json --seed 1"
  "run --headless --json --seed 2 --sensor ideal"
  "run --headless --json --scenario table --time-limit 5"
  "--help" "run --help" "replay --help" "scan --help" "plan --help" "pose --help"
  "locus --help" "poles --help" "place --help" "simulate --help" "arm --help"
  "decode --help" "emulate --help" "calibrate --help" "dashboard --help"
)
differ=0
for c in "${commands[@]}"; do
  # shellcheck disable=SC2086
  a=$("$before" $c 2>/dev/null; echo "exit $?")
  # shellcheck disable=SC2086
  b=$("$after" $c 2>/dev/null; echo "exit $?")
  if [ "$a" != "$b" ]; then
    echo "DIFFERS: reorient $c"
    diff <(echo "$a") <(echo "$b") | head -10
    differ=$((differ + 1))
  fi
done
echo "${#commands[@]} commands, $differ differ"
[ "$differ" = 0 ]
