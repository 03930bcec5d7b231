#!/bin/sh
# A sweep killed with SIGKILL at several moments, then resumed with --resume, ends with a
# trials.csv and summary.json identical to an uninterrupted run's; at least one kill must have
# left completed rows behind (a resume that had something to keep).
# Usage: sigkill_resume.sh WABENCH CONFIG WORKDIR
set -u
wabench=$1
config=$2
work=$3
args="--threads 2 --trials 6 --quiet"
rm -rf "$work" && mkdir -p "$work" || exit 1
"$wabench" sweep "$config" --out "$work/full" $args > /dev/null || exit 1
interrupted=0
kept=0
total=$(($(wc -l < "$work/full/trials.csv") - 1))
for delay in 0.05 0.5 1.5 3 4.5; do
  out="$work/killed_$delay"
  "$wabench" sweep "$config" --out "$out" $args > /dev/null 2>&1 &
  pid=$!
  sleep "$delay"
  kill -KILL "$pid" 2> /dev/null
  wait "$pid"
  status=$?
  rows=0
  [ -f "$out/trials.csv" ] && rows=$(($(wc -l < "$out/trials.csv") - 1))
  if [ "$status" -eq 137 ]; then interrupted=$((interrupted + 1)); fi
  if [ "$status" -eq 137 ] && [ "$rows" -gt 0 ] && [ "$rows" -lt "$total" ]; then kept=$((kept + 1)); fi
  resume=--resume
  [ -d "$out" ] || resume=""  # killed before the folder was in place: start it
  "$wabench" sweep "$config" --out "$out" $args $resume > "$out.log" 2>&1 || {
    cat "$out.log"
    exit 1
  }
  if ! cmp -s "$work/full/trials.csv" "$out/trials.csv"; then
    echo "killed after $delay s: resumed trials.csv differs from the uninterrupted run"
    diff "$work/full/trials.csv" "$out/trials.csv" | head -5
    exit 1
  fi
  if ! cmp -s "$work/full/summary.json" "$out/summary.json"; then
    echo "killed after $delay s: resumed summary.json differs from the uninterrupted run"
    diff "$work/full/summary.json" "$out/summary.json" | head -5
    exit 1
  fi
  echo "killed after $delay s (exit $status) with $rows rows on disk; $(head -1 "$out.log")"
done
# At least two kills must have landed mid-run, or the test proved nothing.
[ "$interrupted" -ge 2 ] || { echo "only $interrupted runs were interrupted"; exit 1; }
[ "$kept" -ge 1 ] || { echo "no kill left completed rows behind: the resumes kept nothing"; exit 1; }
echo "identical after $interrupted interrupted runs ($kept with completed rows kept)"
