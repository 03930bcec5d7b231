#!/bin/sh
# End-to-end check of tools/plot_trial.py on a run folder an e2e test wrote.
# usage: plot_trial_test.sh PYTHON SCRIPT RUN_DIR WORK_DIR PNG...
# Draws RUN_DIR's figures (default output folder), checks each PNG, then bad input: each
# must exit with code 2 and a message naming the missing file or column.
set -u
py=$1 script=$2 run=$3 work=$4
shift 4
. "$(dirname "$0")/plot_test_lib.sh"

rm -rf "$run/plots"
"$py" "$script" "$run" || fail "plot_trial.py exited $? on $run"
for png in "$@"; do
  check_png "$run/plots/$png"
done

rm -rf "$work" && mkdir -p "$work"
expect_error no_folder "no such folder" "$work/absent"

mkdir "$work/no_config"
cp "$run/trials.csv" "$work/no_config/" && ln -s "$run/trace.csv" "$work/no_config/trace.csv"
expect_error no_config "config.json: no such file" "$work/no_config"

mkdir "$work/no_trace"
cp "$run/config.json" "$run/trials.csv" "$work/no_trace/"
expect_error no_trace "no trace.csv" "$work/no_trace"

mkdir "$work/trials_column"
cp "$run/config.json" "$work/trials_column/" && ln -s "$run/trace.csv" "$work/trials_column/"
col=$(head -1 "$run/trials.csv" | tr ',' '\n' | grep -n -x release_com_to_line_m | cut -d: -f1)
cut -d, --complement -f "$col" "$run/trials.csv" > "$work/trials_column/trials.csv"
expect_error trials_column "trials.csv: missing column release_com_to_line_m" "$work/trials_column"

mkdir "$work/trace_column"
cp "$run/config.json" "$run/trials.csv" "$work/trace_column/"
col=$(head -1 "$run/trace.csv" | tr ',' '\n' | grep -n -x com_batch_x_m | cut -d: -f1)
head -50 "$run/trace.csv" | cut -d, --complement -f "$col" > "$work/trace_column/trace.csv"
expect_error trace_column "trace.csv: missing column com_batch_x_m" "$work/trace_column"
echo "all passed"
