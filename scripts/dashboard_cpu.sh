#!/usr/bin/env bash
# The CPU the dashboard uses beside the loop's own: run the release `reorient dashboard`
# in a tmux terminal for DURATION seconds (default 30) and read each thread's user+system
# time from /proc/PID/task/*/stat. The simulation runs on the thread `reorient-sim`; the
# dashboard is the main thread (event loop and drawing) and its input thread. A second
# after the start it presses space (pause): the arm holds and the loop goes on scanning,
# estimating and publishing at 100 frames/s, so both sides work all the time (a finished
# or unplannable run would leave the loop idle).
#   scripts/dashboard_cpu.sh [DURATION] [extra dashboard flags...]
set -euo pipefail
cd "$(dirname "$0")/.."
duration=${1:-30}
shift || true
cargo build --release -q
sock="dashcpu-$$"
tmux -L "$sock" -f /dev/null new-session -d -s cpu -x 160 -y 48 \
  "target/release/reorient dashboard $*; sleep 5"
trap 'tmux -L "$sock" kill-server 2>/dev/null || true' EXIT
sleep 1
pid=$(pgrep -n -f "target/release/reorient dashboard")
tmux -L "$sock" send-keys -t cpu Space
sleep "$duration"
tick=$(getconf CLK_TCK)
for task in /proc/"$pid"/task/*; do
  name=$(cat "$task/comm")
  # fields 14 and 15 of stat: utime and stime in clock ticks (after the "(comm)" field)
  read -r ut st < <(sed 's/^.*) //' "$task/stat" | awk '{print $12, $13}')
  echo "$name $ut $st"
done | awk -v d="$duration" -v hz="$tick" '
  { t[$1] += ($2 + $3) / hz }
  END { for (n in t) printf "%-14s %7.2f s CPU over %d s = %5.1f %% of one core\n", n, t[n], d, 100 * t[n] / d }'
tmux -L "$sock" send-keys -t cpu q
