#!/bin/sh
# `wabench twin` of a simulated run folder (the twin of a simulation is itself: every row passes)
# and tools/plot_twin.py on it; then bad input, which must exit 2 naming the missing file.
# usage: plot_twin_test.sh PYTHON SCRIPT WABENCH RUN_DIR WORK_DIR
set -u
py=$1 script=$2 wabench=$3 run=$4 work=$5
. "$(dirname "$0")/plot_test_lib.sh"

rm -rf "$work" && mkdir -p "$work"
"$wabench" twin "$run" --out "$work/twin" > "$work/twin.out" || {
  cat "$work/twin.out"
  fail "wabench twin of a simulated run exited $?, expected 0 (a simulation is its own twin)"
}
grep -q " 0 failed" "$work/twin.out" || fail "twin table lacks '0 failed'"
"$py" "$script" "$run" --twin "$work/twin" --out "$work/plots" || fail "plot_twin.py exited $?"
for png in wrench.png torque.png tcp.png com_estimate.png; do
  check_png "$work/plots/$png"
done
expect_error no_folder "no such folder" "$work/absent"
mkdir "$work/no_twin"
expect_error no_twin_json "twin.json: no such file" "$run" --twin "$work/no_twin"
echo "all passed"
