#!/usr/bin/env bash
# The behaviour gate of a restructuring: results must not change.
#
#   tools/behaviour_gate.sh record BIN DIR         with the build before the change (BIN: its bin/)
#   tools/behaviour_gate.sh check  BIN DIR [WORK]  with the build after it (WORK: where the new
#                                                  files go, default a fresh folder in /tmp)
#
# record runs the simulated gate set (paper_representative seeds 1-3, paper_stacking seed 1,
# acceptance/slip, the first 100 trials of monte_carlo_1000) into DIR/ref, records one runner run
# folder against `wabench serve` into DIR/robot_run (real time does not repeat, so this is made
# once), and keeps what `wabench twin` prints of it. check runs the same set into WORK and
# compares trials.csv, summary.json and trace.csv byte for byte, replays DIR/robot_run (every
# command and estimate bit for bit) and compares the twin's printed numbers. Exit 0 when all hold.
set -euo pipefail
mode=${1:?record or check}
bin=$(cd "${2:?build/bin of the build to use}" && pwd)
dir=${3:?gate folder}
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "$mode" = check ] && [ ! -f "$dir/ref/twin.txt" ]; then
  echo "error: $dir holds no recorded gate (run: $0 record BIN_OF_THE_OLD_BUILD $dir)" >&2
  exit 2
fi
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)

simulate() {  # $1: output folder
  local out=$1
  rm -rf "$out"
  mkdir -p "$out"
  for s in 1 2 3; do
    "$bin/wabench" run "$root/sweeps/paper_representative.json" --seed "$s" \
      --out "$out/representative_s$s" >/dev/null
  done
  "$bin/wabench" run "$root/sweeps/paper_stacking.json" --seed 1 --out "$out/stacking_s1" >/dev/null
  "$bin/wabench" sweep "$root/sweeps/acceptance/slip.json" --out "$out/slip" --quiet >/dev/null
  "$bin/wabench" sweep "$root/sweeps/monte_carlo_1000.json" --trials 100 \
    --out "$out/monte_carlo_100" --quiet >/dev/null
}

twin_numbers() {  # $1: run folder, $2: twin output folder; what it prints, minus the path lines
  rm -rf "$2"
  set +e
  "$bin/wabench" twin "$1" --out "$2" | grep -v '^wrote '
  set -e
}

case "$mode" in
  record)
    simulate "$dir/ref"
    rm -rf "$dir/robot_run"
    log=$(mktemp)
    "$bin/wabench" serve "$root/sweeps/virtual_ur5e.json" --exit-after-program >"$log" 2>&1 &
    serve_pid=$!
    for _ in $(seq 100); do grep -q '^wabench serve:' "$log" && break; sleep 0.1; done
    "$bin/ur5e_rtde_runner" "$root/sweeps/virtual_ur5e.json" --out "$dir/robot_run" >/dev/null
    wait "$serve_pid"
    rm -f "$log"
    "$bin/wabench" metrics "$dir/robot_run" >/dev/null
    twin_numbers "$dir/robot_run" "$dir/ref_twin" >"$dir/ref/twin.txt"
    echo "recorded $dir/ref and $dir/robot_run"
    ;;
  check)
    work=${4:-$(mktemp -d /tmp/behaviour_gate.XXXXXX)}
    mkdir -p "$work"
    work=$(cd "$work" && pwd)
    simulate "$work/new"
    rm -rf "$work/robot_run"
    cp -r "$dir/robot_run" "$work/robot_run"
    failed=0
    while IFS= read -r f; do
      rel=${f#"$dir/ref/"}
      if ! cmp -s "$f" "$work/new/$rel"; then
        echo "DIFFERS: $rel"
        failed=1
      fi
    done < <(find "$dir/ref" \( -name trials.csv -o -name summary.json -o -name trace.csv \) | sort)
    "$bin/wabench" replay "$work/robot_run" || failed=1
    twin_numbers "$work/robot_run" "$work/twin" >"$work/new/twin.txt"
    if ! cmp -s "$dir/ref/twin.txt" "$work/new/twin.txt"; then
      echo "DIFFERS: the twin's printed numbers"
      diff "$dir/ref/twin.txt" "$work/new/twin.txt" | head -20
      failed=1
    fi
    # twin.json too, less the run folder it names
    strip_paths='import json, sys; j = json.load(open(sys.argv[1])); j.pop("run", None); print(json.dumps(j, sort_keys=True))'
    if ! cmp -s <(/usr/bin/python3 -c "$strip_paths" "$dir/ref_twin/twin.json") \
        <(/usr/bin/python3 -c "$strip_paths" "$work/twin/twin.json"); then
      echo "DIFFERS: twin.json"
      failed=1
    fi
    [ "$failed" = 0 ] && echo "gate: every file byte-identical, replay bit for bit, twin the same ($work)"
    exit "$failed"
    ;;
  *)
    echo "usage: $0 record|check BIN DIR" >&2
    exit 2
    ;;
esac
