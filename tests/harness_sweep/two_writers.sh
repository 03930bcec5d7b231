#!/bin/sh
# Two processes on one --out: a sweep, then a --resume of the same folder while the first still
# writes. The second exits 2 naming the first one's pid; the first completes every row.
# Usage: two_writers.sh WABENCH CONFIG WORKDIR
set -u
wabench=$1
config=$2
work=$3
out="$work/run"
rm -rf "$work" && mkdir -p "$work" || exit 1
"$wabench" sweep "$config" --out "$out" --threads 1 --quiet > "$work/first.log" 2>&1 &
first=$!
i=0
while [ ! -f "$out/manifest.json" ] && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
[ -f "$out/manifest.json" ] || { echo "the first sweep never created its folder"; exit 1; }
"$wabench" sweep "$config" --out "$out" --threads 1 --quiet --resume > "$work/second.log" 2>&1
second=$?
wait "$first"
first_status=$?
cat "$work/second.log"
[ "$second" -eq 2 ] || { echo "second writer exited $second, expected 2"; exit 1; }
grep -q "being written by another process (pid $first)" "$work/second.log" ||
  { echo "the message does not name pid $first"; exit 1; }
[ "$first_status" -eq 0 ] || { cat "$work/first.log"; echo "first writer exited $first_status"; exit 1; }
rows=$(($(wc -l < "$out/trials.csv") - 1))
[ "$rows" -eq 8 ] || { echo "trials.csv holds $rows rows, expected 8"; exit 1; }
echo "second writer refused (exit 2), first completed all $rows rows"
