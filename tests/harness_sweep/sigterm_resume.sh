#!/bin/sh
# A sweep that receives SIGTERM (SLURM's preemption, requeue and time-limit signal) or SIGINT
# once rows are on disk stops between trials: exit 143 / 130, a message naming the signal and the
# --resume command, only whole rows in trials.csv, the manifest not completed; the resume ends
# with a trials.csv and summary.json identical to an uninterrupted run's.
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
for sig in TERM INT; do
  out="$work/stopped_$sig"
  "$wabench" sweep "$config" --out "$out" $args > "$out.log" 2>&1 &
  pid=$!
  # signal once the first rows are on disk (polled; 60 s bound, a trial takes well under 1 s)
  waited=0
  while [ "$(cat "$out/trials.csv" 2> /dev/null | wc -l)" -lt 3 ]; do
    sleep 0.05
    waited=$((waited + 1))
    [ "$waited" -lt 1200 ] || { echo "no rows after 60 s"; kill -KILL "$pid"; exit 1; }
  done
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
  "$wabench" sweep "$config" --out "$out" $args --resume > "$out.resume.log" 2>&1 || {
    cat "$out.resume.log"
    exit 1
  }
  cmp -s "$work/full/trials.csv" "$out/trials.csv" || { echo "SIG$sig: resumed trials.csv differs"; exit 1; }
  cmp -s "$work/full/summary.json" "$out/summary.json" || { echo "SIG$sig: resumed summary.json differs"; exit 1; }
  echo "SIG$sig: exit $status with $rows of $total rows; $(head -1 "$out.resume.log")"
done
echo "stopped and resumed identically on SIGTERM and SIGINT"
