#!/bin/sh
# End-to-end check of tools/plot_sweep.py on a sweep folder an e2e test wrote.
# usage: plot_sweep_test.sh PYTHON SCRIPT RUN_DIR WORK_DIR METRIC AXIS
# Plots METRIC against AXIS, checks the PNG and --list, then bad input: each must exit with
# code 2 and a message naming the missing metric, axis or file and listing what exists.
set -u
py=$1 script=$2 run=$3 work=$4 metric=$5 axis=$6
. "$(dirname "$0")/plot_test_lib.sh"

rm -rf "$work" && mkdir -p "$work"
out="$work/$metric.png"
"$py" "$script" "$run" --metric "$metric" --x "$axis" --out "$out" || fail "plot_sweep.py exited $?"
check_png "$out"
"$py" "$script" "$run" --all --metric "$metric" --x "$axis" --out "$work/all.png" \
  || fail "--all exited $?"

"$py" "$script" "$run" --list > "$work/list.out" || fail "--list exited $?"
grep -q "^  $axis  grid" "$work/list.out" || fail "--list lacks the axis $axis"
grep -q "^  $metric\$" "$work/list.out" || fail "--list lacks the metric $metric"
echo "ok: --list"

expect_error bad_metric "no metric no_such_metric; metrics: " "$run" --metric no_such_metric \
  --x "$axis"
grep -qF "$metric" "$work/bad_metric.err" || fail "bad_metric: the metrics are not listed"
expect_error bad_axis "no axis no.such.axis" "$run" --metric "$metric" --x no.such.axis
grep -qF "grid axes: $axis" "$work/bad_axis.err" || fail "bad_axis: the axes are not listed"
mkdir "$work/empty"
expect_error no_trials "trials.csv: no such file" "$work/empty" --list
echo "all passed"
