#!/bin/sh
# Every bad input exits 2 with a message naming the file, key path or option, what was given and
# what is allowed. One row per bad input: name | expected text | command (run in WORK).
# Usage: bad_inputs.sh WABENCH RUNNER SWEEPS_DIR WORK
set -u
wabench=$1
runner=$2
sweeps=$3
work=$4
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1

# Inputs the rows use.
printf '{"trial": {"seed": 1e999}}' > big_number.json
printf '{"description": 5}' > description.json
printf '{"controller": {"gripper": {"grip_force_N": 50, "grip_force_N": 60}}}' > duplicate.json
printf '{"scene": {"payload": {"com_offset_block_m": [0, 0.04, 0]}}}' > com_outside.json
printf '{"base_file": 3, "axes": []}' > base_file.json
printf '{"base_file": "%s/paper_representative.json", "trials_per_cell": 2, "trace_trials": [99]}' \
  "$sweeps" > trace_trials.json
printf '{"base_file": "%s/paper_representative.json", "axes": [{"path": "controller.com.window_s", "uniform": [2, 1]}]}' \
  "$sweeps" > uniform.json
printf '{"base_file": "%s/paper_representative.json", "axes": [{"path": "sensor.preset", "values": ["ideal", "ur5ee"]}]}' \
  "$sweeps" > preset.json
printf '{"runner": {"frequency_hz": 250}}' > frequency.json
# The simulator's sections, which the runner checks against the committed schema.
printf '{"scene": {"bogus": 1}}' > scene_key.json
printf '{"sensor": {"force_noise_std_N": "x"}}' > sensor_type.json
printf '{"trial": {"objects": [{"mass_kg": -1}]}}' > trial_range.json
printf '{"twin": {"tolerances": {"mass": 1}}}' > twin_key.json
printf 'not a folder\n' > a_file
# Traces for sensor-noise: only the columns it reads, 500 Hz, still unless the TCP speed is set.
noise_trace() { # ROWS MOVING_FROM MOVING_TO
  awk -v rows="$1" -v m0="$2" -v m1="$3" 'BEGIN {
    srand(1)
    print "time_s,ft_raw_fx_N,ft_raw_fy_N,ft_raw_fz_N,ft_raw_tx_Nm,ft_raw_ty_Nm,ft_raw_tz_Nm,tcp_speed_vx_m_per_s,tcp_speed_vy_m_per_s,tcp_speed_vz_m_per_s,tcp_speed_wx_rad_per_s,tcp_speed_wy_rad_per_s,tcp_speed_wz_rad_per_s"
    for (k = 1; k <= rows; k++)
      printf "%.3f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%s,0,0,0,0,0\n", 0.002 * k, rand() - 0.5,
             rand() - 0.5, rand() - 12, (rand() - 0.5) / 20, (rand() - 0.5) / 20,
             (rand() - 0.5) / 20, (k >= m0 && k <= m1) ? "0.05" : "0"
  }'
}
noise_trace 1000 0 0 > still.csv
noise_trace 100 0 0 > short.csv
noise_trace 1000 601 699 > moving.csv
sed '5s/^\([^,]*\),\([^,]*\),[^,]*/\1,\2,abc/' still.csv > bad_cell.csv
printf 'time_s,ft_raw_fx_N\n0.002,1\n' > columns.csv
: > empty.csv
"$wabench" sweep "$sweeps/quick.json" --trials 1 --out done --quiet > /dev/null 2>&1 || exit 1
cp -r done garbage_index
sed -i '2s/^[0-9]*/x7/' garbage_index/trials.csv
sed -i 's/"completed": true/"completed": false/' garbage_index/manifest.json
cp -r done incomplete
sed -i 's/"completed": true/"completed": false/' incomplete/manifest.json
# A recorded run folder (wabench run: a trace) for metrics, replay and twin; one posing as a dry run.
"$wabench" run "$sweeps/quick.json" --trial 0 --out recorded > /dev/null 2>&1 || exit 1
cp -r recorded dry_run
sed -i 's/"kind": "sweep"/"kind": "robot-dry-run"/' dry_run/manifest.json
printf '{"replay_runs": ["recorded"], "axes": [{"path": "sensor.preset", "values": ["ideal"]}]}' \
  > replay_preset.json
printf '{"replay_runs": ["recorded"], "trials_per_cell": 3}' > replay_key.json
printf '{"replay_runs": ["recorded"], "axes": []}' > replay_ok.json
printf '{"twin": {"tolerances": {"mass_kg": -1}}}' > twin_tolerance.json
# Corrupted copies of a recorded folder: dry_run (kind robot-dry-run) for metrics, recorded for
# replay and twin. corrupt NAME FROM: a copy; cell NAME COLUMN LINE VALUE: one cell replaced.
corrupt() { rm -rf "$1" && cp -r "$2" "$1"; }
cell() {
  awk -F, -v OFS=, -v col="$2" -v line="$3" -v value="$4" \
    'NR == 1 { for (i = 1; i <= NF; i++) if ($i == col) c = i } NR == line { $c = value } 1' \
    "$1/trace.csv" > "$1/trace.tmp" && mv "$1/trace.tmp" "$1/trace.csv"
}
for bad in nan:q2_rad:50:nan inf:tcp_x_m:51:inf overflow:ft_raw_fz_N:52:1e999 hex:q2_rad:53:0x1p3 \
  phase:phase_id:400:999 layer_negative:layer:401:-1 layer_999:layer:402:999 \
  rank:com_rank:403:1e19 empty_input:q0_rad:60:; do
  name=${bad%%:*}; rest=${bad#*:}; col=${rest%%:*}; rest=${rest#*:}; line=${rest%%:*}
  corrupt "m_$name" dry_run && cell "m_$name" "$col" "$line" "${rest#*:}"
done
corrupt m_backwards dry_run && cell m_backwards timestamp_s 200 0.001
corrupt m_gap dry_run && awk -F, -v OFS=, 'NR >= 300 { $2 = $2 + 2 } 1' dry_run/trace.csv > m_gap/trace.csv
corrupt m_duplicate dry_run && awk -F, -v OFS=, '{ print $0 "," $8 }' dry_run/trace.csv > m_duplicate/trace.csv
corrupt m_short_row dry_run && awk -F, 'NR == 100 { print $1 "," $2; next } 1' dry_run/trace.csv > m_short_row/trace.csv
corrupt m_empty dry_run && : > m_empty/trace.csv
corrupt m_binary dry_run && head -c 3000 /dev/urandom | tr -d '\n' > m_binary/trace.csv
corrupt m_torn_header dry_run && head -c 500 dry_run/trace.csv > m_torn_header/trace.csv
corrupt m_kind_type dry_run && sed -i 's/"kind": "robot-dry-run"/"kind": 5/' m_kind_type/manifest.json
corrupt m_observed_type dry_run && sed -i 's/^{/{"observed": [1],/' m_observed_type/manifest.json
corrupt m_stop_type dry_run && sed -i 's/^{/{"stop_reason": 7,/' m_stop_type/manifest.json
corrupt m_array dry_run && printf '[1, 2]' > m_array/manifest.json
corrupt m_folder dry_run && rm m_folder/manifest.json && mkdir m_folder/manifest.json
corrupt m_hash dry_run && sed -i 's/^{/{"controller_hash": "0000",/' m_hash/manifest.json
corrupt r_kind recorded && sed -i 's/"kind": "sweep"/"kind": "banana"/' r_kind/manifest.json
corrupt r_schema recorded && sed -i 's/^{/{"trace_schema_version": 99,/' r_schema/manifest.json
corrupt t_nan recorded && cell t_nan q2_rad 50 nan
corrupt t_gap recorded && awk -F, -v OFS=, 'NR >= 300 { $2 = $2 + 2 } 1' recorded/trace.csv > t_gap/trace.csv
printf 'keep me\n' > existing_trace.csv
printf '{"controller": {"com": {"excitation_accel_m_per_s2": 0}, "slip": {"creep_check": "transport"}}}' \
  > no_excitation.json

fail=0
rows=0
check() {
  name=$1
  expected=$2
  shift 2
  rows=$((rows + 1))
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne 2 ]; then
    echo "FAIL $name: exit $rc, expected 2"
    echo "$out" | head -3
    fail=$((fail + 1))
  elif ! printf '%s' "$out" | grep -qF -- "$expected"; then
    echo "FAIL $name: the message lacks '$expected':"
    echo "$out" | head -3
    fail=$((fail + 1))
  else
    echo "ok   $name: $(printf '%s' "$out" | grep -F -- "$expected" | head -1)"
  fi
}

check missing_config_run "config: File does not exist: nope.json" "$wabench" run nope.json
check missing_config_sweep "config: File does not exist: nope.json" "$wabench" sweep nope.json
check missing_config_runner "config: File does not exist: nope.json" "$runner" nope.json
check shard_letters "--shard 'a/b': expected K/N" "$wabench" sweep "$sweeps/quick.json" --shard a/b --out s1
check shard_trailing "--shard '1/2x': expected K/N" "$wabench" sweep "$sweeps/quick.json" --shard 1/2x --out s2
check shard_above "--shard '3/2': expected K/N" "$wabench" sweep "$sweeps/quick.json" --shard 3/2 --out s3
check threads_negative "--threads: Value -1 not in range 0 to 4096" "$wabench" sweep "$sweeps/quick.json" --threads -1
check trials_zero "--trials: Value 0 not in range 1 to 100000000" "$wabench" sweep "$sweeps/quick.json" --trials 0
check number_overflow "big_number.json is not valid JSON" "$wabench" run big_number.json --out s4
check description_type "invalid value at description: got 5, expected a string" "$wabench" run description.json --out s5
check base_file_type "invalid value at sweep.base_file: got 3" "$wabench" sweep base_file.json --out s6
check duplicate_key "key controller.gripper.grip_force_N is given twice" "$wabench" run duplicate.json --out s7
check trace_trials_range "sweep.trace_trials: got 99, expected trial indices 0-1" "$wabench" sweep trace_trials.json --out s8
check uniform_reversed "sweep.axes[0].uniform: got [2, 1], expected [low, high] with low <= high" "$wabench" sweep uniform.json --out s9
check preset_unknown 'sweep axis sensor.preset = "ur5ee": invalid value at sensor.preset: got "ur5ee", expected a sensor preset, one of "ideal", "ur5e", "high"' "$wabench" sweep preset.json --out s11
check com_outside_block "payload.com_offset_block_m[1]: got 0.04, expected within 90 % of the half extent: |value| <= 0.018 m" "$wabench" run com_outside.json --out s10
check garbage_index "trials.csv row 1: trial index 'x7' is not a trial of this sweep" "$wabench" sweep "$sweeps/quick.json" --trials 1 --out garbage_index --resume --quiet
check out_is_a_file "--out a_file is a file, not a run folder" "$wabench" sweep "$sweeps/quick.json" --trials 1 --out a_file
check compare_incomplete "incomplete is not complete" "$wabench" compare done incomplete
check runner_frequency "runner.frequency_hz = 250 contradicts controller.safety.nominal_period_s = 0.002" "$runner" frequency.json
check serve_controller_version "--controller-version 'five': expected MAJOR.MINOR.BUGFIX" "$wabench" serve "$sweeps/virtual_ur5e.json" --port-rtde 0 --port-script 0 --controller-version five
check noise_missing_trace "trace: File does not exist: nope.csv" "$wabench" sensor-noise nope.csv
check noise_empty_trace "empty.csv is empty: expected a trace CSV" "$wabench" sensor-noise empty.csv
check noise_missing_columns "columns.csv: missing columns ft_raw_fy_N, ft_raw_fz_N" "$wabench" sensor-noise columns.csv
check noise_not_a_number "bad_cell.csv line 5, column ft_raw_fy_N: got 'abc', expected a finite number" "$wabench" sensor-noise bad_cell.csv
check noise_from_text "Could not convert: --from = x" "$wabench" sensor-noise still.csv --from x
check noise_from_not_below_to "--from 1.5 is not below --to 0.5: expected a stretch from < to" "$wabench" sensor-noise still.csv --from 1.5 --to 0.5
check noise_to_outside "--to 50: outside the trace (the trace still.csv spans time_s 0.002 to 2 s)" "$wabench" sensor-noise still.csv --to 50
check noise_from_outside "--from -3: outside the trace" "$wabench" sensor-noise still.csv --from -3 --to 1
check noise_stretch_too_short "--from 0.1 --to 0.3 holds 101 samples; estimating the noise needs at least 200 samples (0.4 s at 500 Hz)" "$wabench" sensor-noise still.csv --from 0.1 --to 0.3
check noise_found_too_short "short.csv: the longest still stretch is 0.002-0.2 s (100 samples" "$wabench" sensor-noise short.csv
check noise_arm_moving "moving.csv: the arm is not still in --from 0.1 --to 1.9: the TCP moves at 0.05 m/s at time_s 1.202 s" "$wabench" sensor-noise moving.csv --from 0.1 --to 1.9
check noise_still_speed "--still-speed: got 0, expected a number > 0" "$wabench" sensor-noise still.csv --still-speed 0
check metrics_observed "--observed '0=fell': expected LAYER=balanced or LAYER=toppled" "$wabench" metrics recorded --observed 0=fell
check metrics_simulated_folder "recorded is a run of kind 'sweep', not a robot run" "$wabench" metrics recorded
check metrics_not_recorded "done: not a recorded run folder (no trace.csv)" "$wabench" metrics done
check metrics_trace_needs_config "metrics of a trace file needs --config" "$wabench" metrics recorded/trace.csv
check metrics_observed_layer "--observed 3=...: the run has 1 layer(s)" "$wabench" metrics recorded/trace.csv --config recorded/config.json --out m1 --observed 3=balanced
check replay_set_scene "--set scene.payload.mass_kg: a replay changes controller parameters only" "$wabench" replay recorded --set scene.payload.mass_kg=2
check replay_set_form "--set 'controller.com.window_s': expected PATH=VALUE" "$wabench" replay recorded --set controller.com.window_s
check replay_set_unknown "unknown path controller.com.nope" "$wabench" replay recorded --set controller.com.nope=1
check replay_set_value "invalid value at controller.com.window_s: got -1" "$wabench" replay recorded --set controller.com.window_s=-1
check replay_out_exists "--out done exists and is not an empty folder" "$wabench" replay recorded --out done
check replay_sweep_axis "replay sweep axis sensor.preset: a replay changes controller parameters only" "$wabench" sweep replay_preset.json --out r1
check replay_sweep_key "unknown key trials_per_cell in a replay sweep" "$wabench" sweep replay_key.json --out r2
check replay_sweep_trials "--trials: a replay sweep runs each recorded run once per cell" "$wabench" sweep replay_ok.json --trials 2 --out r3
check twin_dry_run "dry_run is a dry run: the arm was commanded to stand still" "$wabench" twin dry_run
check twin_out_exists "--out done exists and is not an empty folder" "$wabench" twin recorded --out done
check twin_tolerance "invalid value at twin.tolerances.mass_kg: got -1" "$wabench" run twin_tolerance.json --out t1
check runner_out_not_empty "--out done exists and is not an empty folder; a robot run is never overwritten" "$runner" "$sweeps/virtual_ur5e.json" --out done
check runner_out_and_trace "--trace excludes --out" "$runner" "$sweeps/virtual_ur5e.json" --out r4 --trace r4.csv
check tool_window_range "--id-window-s: Value 1 not in range 2" "$wabench" identify-tool "$sweeps/paper_representative.json" --id-window-s 1
check tool_blocks_per_period "tool_identification.window_s: expected at least one excitation period per block: got 8.000000 s at 2.000000 Hz" "$wabench" identify-tool "$sweeps/paper_representative.json" --id-blocks 64
check tool_no_excitation "controller.com.excitation_accel_m_per_s2: the tool identification needs an excitation" "$wabench" identify-tool no_excitation.json
check tool_out_exists "--out a_file exists; it is never overwritten" "$wabench" identify-tool "$sweeps/paper_representative.json" --out a_file
check tool_sweep_config "unknown key axes in the trial config" "$wabench" identify-tool "$sweeps/quick.json"
check runner_tool_blocks "tool_identification.window_s: expected at least one excitation period per block" "$runner" "$sweeps/virtual_ur5e.json" --identify-tool --id-blocks 64
check metrics_nan "m_nan/trace.csv line 50, column q2_rad: got 'nan', expected a finite number" "$wabench" metrics m_nan
check metrics_inf "m_inf/trace.csv line 51, column tcp_x_m: got 'inf', expected a finite number" "$wabench" metrics m_inf
check metrics_overflow "line 52, column ft_raw_fz_N: got '1e999', expected a finite number" "$wabench" metrics m_overflow
check metrics_hex "line 53, column q2_rad: got '0x1p3', expected a finite number" "$wabench" metrics m_hex
check metrics_phase_id "line 400, column phase_id: got '999', expected a whole number 0 to 20" "$wabench" metrics m_phase
check metrics_layer_negative "line 401, column layer: got '-1', expected a whole number 0 to" "$wabench" metrics m_layer_negative
check metrics_layer_beyond "line 402, column layer: got 999, expected a layer 0 to 0 (controller.placement.layers" "$wabench" metrics m_layer_999
check metrics_rank "line 403, column com_rank: got '1e19', expected a whole number 0 to 3" "$wabench" metrics m_rank
check metrics_empty_input "m_empty_input/trace.csv line 60, column q0_rad: empty, expected a value" "$wabench" metrics m_empty_input
check metrics_time_backwards "line 200, column timestamp_s: 0.001 after" "$wabench" metrics m_backwards
check metrics_gap "line 300, column timestamp_s: a gap of 2.002000 s" "$wabench" metrics m_gap
check metrics_duplicate_header "m_duplicate/trace.csv line 1: column q2_rad appears twice" "$wabench" metrics m_duplicate
check metrics_short_row "m_short_row/trace.csv line 100: a row of 2 fields, the header has" "$wabench" metrics m_short_row
check metrics_empty_trace "m_empty/trace.csv has no header line" "$wabench" metrics m_empty
check metrics_binary_trace "m_binary/trace.csv has no header line" "$wabench" metrics m_binary
check metrics_torn_header "m_torn_header/trace.csv has no header line" "$wabench" metrics m_torn_header
check metrics_kind_type "m_kind_type/manifest.json: kind is 5, expected a string" "$wabench" metrics m_kind_type
check metrics_observed_type "m_observed_type/manifest.json: observed is [1], expected an object" "$wabench" metrics m_observed_type
check metrics_stop_type "m_stop_type/manifest.json: stop_reason is 7, expected a string" "$wabench" metrics m_stop_type
check metrics_manifest_array "m_array/manifest.json: expected a JSON object, got array" "$wabench" metrics m_array
check metrics_manifest_folder "m_folder/manifest.json is a folder: expected a JSON file" "$wabench" metrics m_folder
check metrics_config_edited "m_hash/config.json: its controller section hashes to" "$wabench" metrics m_hash
check replay_kind "r_kind/manifest.json: kind \"banana\" is no run of this project" "$wabench" replay r_kind
check replay_schema "r_schema/manifest.json: trace_schema_version 99, expected 4 to" "$wabench" replay r_schema
check replay_nan "t_nan/trace.csv line 50, column q2_rad: got 'nan'" "$wabench" replay t_nan
check twin_nan "t_nan/trace.csv line 50, column q2_rad: got 'nan'" "$wabench" twin t_nan
check twin_gap "t_gap/trace.csv line 300, column timestamp_s: a gap of" "$wabench" twin t_gap
check runner_trace_exists "--trace existing_trace.csv exists; a recorded trace is never overwritten" "$runner" "$sweeps/virtual_ur5e.json" --trace existing_trace.csv
check tool_trace_exists "--trace existing_trace.csv exists; it is never overwritten" "$wabench" identify-tool "$sweeps/paper_representative.json" --trace existing_trace.csv
check runner_scene_key "scene_key.json: unknown key scene.bogus" "$runner" scene_key.json
check runner_sensor_type "sensor_type.json: invalid value at sensor.force_noise_std_N: got \"x\", expected" "$runner" sensor_type.json
check runner_trial_range "trial_range.json: invalid value at trial.objects[0].mass_kg: got -1, expected a finite number > 0" "$runner" trial_range.json
check runner_twin_key "twin_key.json: unknown key twin.tolerances.mass" "$runner" twin_key.json
check runner_print_program_exists "--out a_file exists; --print-program writes a new file" "$runner" "$sweeps/virtual_ur5e.json" --print-program --out a_file
check runner_port_zero "--rtde-port: Value 0 not in range 1 to 65535" "$runner" "$sweeps/virtual_ur5e.json" --rtde-port 0
check runner_host_empty "--host: an empty host" "$runner" "$sweeps/virtual_ur5e.json" --host ''
check runner_duration_negative "--max-duration: Value -1 not in range 0.002" "$runner" "$sweeps/virtual_ur5e.json" --max-duration -1
check serve_version_range "--controller-version '99999999999.0.0': expected MAJOR.MINOR.BUGFIX, each 0-999" "$wabench" serve "$sweeps/virtual_ur5e.json" --port-rtde 0 --port-script 0 --controller-version 99999999999.0.0
check serve_not_found_name "--not-found 'no_such_output': expected an RTDE output" "$wabench" serve "$sweeps/virtual_ur5e.json" --port-rtde 0 --port-script 0 --not-found no_such_output

# What the rows above must leave as it was: no twin folder, the trace untouched.
for left in t_nan/twin t_gap/twin; do
  [ ! -e "$left" ] || { echo "FAIL: a failed twin left $left behind"; fail=$((fail + 1)); }
done
[ "$(cat existing_trace.csv)" = "keep me" ] || { echo "FAIL: --trace changed existing_trace.csv"; fail=$((fail + 1)); }
[ "$(cat a_file)" = "not a folder" ] || { echo "FAIL: --out a_file changed the file"; fail=$((fail + 1)); }
echo "$((rows - fail)) passed, $fail failed"
[ "$fail" -eq 0 ]
