#!/bin/sh
# A sweep that receives SIGTERM (SLURM's preemption, requeue and time-limit signal) or SIGINT
# once rows are on disk stops between trials: exit 143 / 130, a message naming the signal and the
# --resume command, only whole rows in trials.csv, the manifest not completed; the resume ends
# with a trials.csv and summary.json identical to an uninterrupted run's. A second stop signal
# ends the sweep at once (like a kill); its resume is identical too.
# Usage: sigterm_resume.sh WABENCH CONFIG WORKDIR
set -u
wabench=$1
config=$2
work=$3
args="--threads 2 --trials 30 --quiet"
rm -rf "$work" && mkdir -p "$work" || exit 1
"$wabench" sweep "$config" --out "$work/full" $args > /dev/null || exit 1
total=$(($(wc -l < "$work/full/trials.csv") - 1))
fields=$(head -1 "$work/full/trials.csv" | awk -F, '{print NF}')
# Starts a sweep into $out (log $out.log) in the background, its pid in $pid, and returns once
# its first rows are on disk (polled; 60 s bound, a trial takes well under 1 s).
start_until_rows() {
  "$wabench" sweep "$config" --out "$out" $args > "$out.log" 2>&1 &
  pid=$!
  waited=0
  while [ "$(cat "$out/trials.csv" 2> /dev/null | wc -l)" -lt 3 ]; do
    sleep 0.05
    waited=$((waited + 1))
    [ "$waited" -lt 1200 ] || { echo "no rows after 60 s"; kill -KILL "$pid"; exit 1; }
  done
}

# Resumes $out and checks its files equal the uninterrupted run's; $1 names the case.
resume_identically() {
  "$wabench" sweep "$config" --out "$out" $args --resume > "$out.resume.log" 2>&1 || {
    cat "$out.resume.log"
    exit 1
  }
  cmp -s "$work/full/trials.csv" "$out/trials.csv" || { echo "$1: resumed trials.csv differs"; exit 1; }
  cmp -s "$work/full/summary.json" "$out/summary.json" || { echo "$1: resumed summary.json differs"; exit 1; }
}

for sig in TERM INT; do
  out="$work/stopped_$sig"
  start_until_rows
  kill -"$sig" "$pid"
  wait "$pid"
  status=$?
  expected=143
  [ "$sig" = INT ] && expected=130
  [ "$status" -eq "$expected" ] || { echo "SIG$sig: exit $status, expected $expected"; cat "$out.log"; exit 1; }
  grep -q "stopped by SIG$sig" "$out.log" || { echo "SIG$sig: no message"; cat "$out.log"; exit 1; }
  grep -q -- "--out $out --resume --trials 30" "$out.log" || { echo "SIG$sig: no resume command"; cat "$out.log"; exit 1; }
  rows=$(($(wc -l < "$out/trials.csv") - 1))
  [ "$rows" -ge 2 ] && [ "$rows" -lt "$total" ] || { echo "SIG$sig: $rows of $total rows kept"; exit 1; }
  awk -F, -v n="$fields" 'NF != n { exit 1 }' "$out/trials.csv" || { echo "SIG$sig: a partial row"; exit 1; }
  [ -z "$(tail -c 1 "$out/trials.csv")" ] || { echo "SIG$sig: the last row has no newline"; exit 1; }
  grep -q '"completed": false' "$out/manifest.json" || { echo "SIG$sig: manifest says completed"; exit 1; }
  resume_identically "SIG$sig"
  echo "SIG$sig: exit $status with $rows of $total rows; $(head -1 "$out.resume.log")"
done
# Two stop signals: both made pending while the process is stopped, so the second arrives while
# the first's stop is under way whatever the timing; the second ends it by that signal.
out="$work/stopped_twice"
start_until_rows
kill -STOP "$pid" && kill -INT "$pid" && kill -TERM "$pid" && kill -CONT "$pid"
wait "$pid"
status=$?
[ "$status" -eq 130 ] || [ "$status" -eq 143 ] || { echo "twice: exit $status, expected death by SIGINT or SIGTERM"; cat "$out.log"; exit 1; }
grep -q "a second stop signal, ending now" "$out.log" || { echo "twice: no message"; cat "$out.log"; exit 1; }
if grep -q "stopped by" "$out.log"; then echo "twice: waited for the running trials"; cat "$out.log"; exit 1; fi
rows=$(($(wc -l < "$out/trials.csv") - 1))
resume_identically twice
echo "twice: exit $status at once with $rows of $total rows; $(head -1 "$out.resume.log")"
echo "stopped and resumed identically on SIGTERM, SIGINT and two signals"
