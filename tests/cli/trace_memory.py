#!/usr/bin/env python3
"""Peak memory of wabench metrics, replay and twin does not grow with the trace.

A recorded run (a simulated one) is stretched into a 1-minute and a 10-minute run folder by
repeating its trace rows, each copy's timestamps moved past the one before (the phases repeat,
which the readers take as any trace). Each tool runs on both; the peak RSS of the long one must
stay within 1.2x of the short one's. Usage: trace_memory.py WABENCH RUN_FOLDER WORK
"""
import os
import shutil
import subprocess
import sys

RATIO_LIMIT = 1.2
TIME_COLUMNS = ("timestamp_s", "time_s")


def time_columns_and_span(trace):
    """The time columns' positions, the rows and the time they span (one period past the last)."""
    with open(trace) as f:
        names = f.readline().rstrip("\n").split(",")
        cols = [names.index(c) for c in TIME_COLUMNS]
        first = last = None
        period = 0.0
        n = 0
        for line in f:
            t = float(line.split(",", cols[0] + 1)[cols[0]])
            first = t if first is None else first
            period = t - last if last is not None else period
            last = t
            n += 1
    return cols, n, last - first + period


def stretched(source, dest, copies):
    """A copy of the run folder whose trace holds its rows `copies` times, time moving on. Read
    a line at a time: this process stays small, and its children start from its size."""
    os.makedirs(dest)
    for name in ("config.json", "manifest.json"):
        shutil.copy(os.path.join(source, name), dest)
    trace = os.path.join(source, "trace.csv")
    cols, n, span = time_columns_and_span(trace)
    with open(os.path.join(dest, "trace.csv"), "w") as out:
        for k in range(copies):
            with open(trace) as f:
                header = f.readline()
                if k == 0:
                    out.write(header)
                for line in f:
                    r = line.rstrip("\n").split(",")
                    for c in cols:
                        r[c] = repr(float(r[c]) + k * span)
                    out.write(",".join(r) + "\n")
    return n * copies, copies * span


def peak_rss_kb(command):
    """Runs command alone in a child; its peak resident set [kB]."""
    pid = os.fork()
    if pid == 0:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.execv(command[0], command)
    _, status, usage = os.wait4(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    return code, usage.ru_maxrss


def main():
    wabench, run, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    rows = {}
    _, _, span = time_columns_and_span(os.path.join(run, "trace.csv"))
    for label, minutes in (("short", 1), ("long", 10)):
        copies = max(1, round(60.0 * minutes / span))
        rows[label] = stretched(run, os.path.join(work, label), copies)
    failed = 0
    for tool in ("metrics", "replay", "twin"):
        rss = {}
        for label in ("short", "long"):
            folder = os.path.join(work, label)
            args = [wabench, tool, folder]
            if tool == "metrics":
                args = [wabench, "metrics", os.path.join(folder, "trace.csv"), "--config",
                        os.path.join(folder, "config.json"), "--out", folder + ".metrics"]
            else:
                args += ["--out", folder + "." + tool]
            code, rss[label] = peak_rss_kb(args)
            # A replay of the repeated rows differs from the recording (exit 1); the rest pass.
            if code not in ((0, 1) if tool != "metrics" else (0,)):
                print(f"FAIL {tool} {label}: exit {code}")
                failed += 1
            shutil.rmtree(folder + "." + tool, ignore_errors=True)
        ratio = rss["long"] / rss["short"]
        verdict = "ok  " if ratio <= RATIO_LIMIT else "FAIL"
        failed += ratio > RATIO_LIMIT
        print(f"{verdict} {tool}: peak RSS {rss['short'] / 1024:.1f} MB over "
              f"{rows['short'][0]} rows ({rows['short'][1]:.0f} s), {rss['long'] / 1024:.1f} MB "
              f"over {rows['long'][0]} rows ({rows['long'][1]:.0f} s): {ratio:.3f}x "
              f"(limit {RATIO_LIMIT}x)")
    shutil.rmtree(work, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
