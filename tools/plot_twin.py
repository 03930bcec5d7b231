#!/usr/bin/python3
"""Overlays a recorded run and its simulated twin (`wabench twin RUN`).

    /usr/bin/python3 tools/plot_twin.py RUN_DIR [--twin DIR] [--out DIR]

RUN_DIR holds the run's trace.csv; the twin's folder (default RUN_DIR/twin) its trace.csv and
twin.json. Writes into DIR (default the twin's folder, plots/):
  wrench.png        conditioned force f, run and twin
  torque.png        torque about the TCP
  tcp.png           TCP position x, y, z
  com_estimate.png  running CoM estimate x, y and the one handed to eq. 17
each against time, the run's task phases shaded, the twin's failed rows in the title.
Exit codes: 0 done, 2 bad input (the message names the file and the missing column or key).
"""

import argparse
import math
import os

from wabench_plotting import InputError, import_pyplot, read_csv, read_json, run

np, plt = import_pyplot("plot_twin.py")

MM = 1000.0
AXES = ("x", "y", "z")


def read_trace(path, columns):
    header, body = read_csv(path, list(columns) + ["phase"])
    if not body:
        raise InputError("%s: no data rows" % path)
    out = {c: np.array([float(r[header.index(c)]) if r[header.index(c)] != "" else math.nan
                        for r in body]) for c in columns}
    out["phase"] = [r[header.index("phase")] for r in body]
    return out


def shade_phases(ax, tr):
    """Alternate shading per phase of the run, names at the top."""
    t, phases = tr["time_s"], tr["phase"]
    start = 0
    k = 0
    for i in range(1, len(phases) + 1):
        if i == len(phases) or phases[i] != phases[start]:
            if k % 2 == 0:
                ax.axvspan(t[start], t[i - 1], color="0.92", lw=0)
            ax.text(0.5 * (t[start] + t[i - 1]), 1.0, phases[start], rotation=90, fontsize=6,
                    va="top", ha="center", transform=ax.get_xaxis_transform(), color="0.4")
            start = i
            k += 1


def overlay(run_tr, twin_tr, columns, labels, scale, unit, title, path):
    fig, axes = plt.subplots(len(columns), 1, figsize=(11, 2.2 * len(columns)), sharex=True)
    for ax, col, label in zip(np.atleast_1d(axes), columns, labels):
        shade_phases(ax, run_tr)
        ax.plot(run_tr["time_s"], scale * run_tr[col], lw=0.8, label="run")
        ax.plot(twin_tr["time_s"], scale * twin_tr[col], lw=0.8, ls="--", label="twin")
        ax.set_ylabel("%s [%s]" % (label, unit))
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(loc="lower right", fontsize=8)
    np.atleast_1d(axes)[0].set_title(title, fontsize=9)
    np.atleast_1d(axes)[-1].set_xlabel("controller time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run_dir")
    p.add_argument("--twin", help="the twin's folder (default RUN_DIR/twin)")
    p.add_argument("--out", help="output folder (default TWIN/plots)")
    a = p.parse_args(argv)
    if not os.path.isdir(a.run_dir):
        raise InputError("%s: no such folder" % a.run_dir)
    twin_dir = a.twin or os.path.join(a.run_dir, "twin")
    report = read_json(os.path.join(twin_dir, "twin.json"))
    for key in ("passed", "rows"):
        if key not in report:
            raise InputError("%s: missing key %s" % (os.path.join(twin_dir, "twin.json"), key))
    wrench = ["f_%s_N" % x for x in AXES] + ["tau_tcp_%s_Nm" % x for x in AXES]
    tcp = ["tcp_%s_m" % x for x in AXES]
    com = ["com_batch_x_m", "com_batch_y_m", "com_used_x_m", "com_used_y_m"]
    columns = ["time_s"] + wrench + tcp + com
    run_tr = read_trace(os.path.join(a.run_dir, "trace.csv"), columns)
    twin_tr = read_trace(os.path.join(twin_dir, "trace.csv"), columns)
    failed = [r["name"] for r in report["rows"] if not r["pass"]]
    verdict = "twin: every row passes" if not failed else \
        "twin: %d failed: %s" % (len(failed), "; ".join(failed[:3]) + (" ..." if len(failed) > 3
                                                                          else ""))
    out = a.out or os.path.join(twin_dir, "plots")
    os.makedirs(out, exist_ok=True)
    overlay(run_tr, twin_tr, wrench[:3], ["f_" + x for x in AXES], 1.0, "N",
            "force on the robot - " + verdict, os.path.join(out, "wrench.png"))
    overlay(run_tr, twin_tr, wrench[3:], ["tau_" + x for x in AXES], 1.0, "N m",
            "torque about the TCP - " + verdict, os.path.join(out, "torque.png"))
    overlay(run_tr, twin_tr, tcp, ["TCP " + x for x in AXES], MM, "mm", "TCP - " + verdict,
            os.path.join(out, "tcp.png"))
    overlay(run_tr, twin_tr, com, ["r_x running", "r_y running", "r_x to eq. 17",
                                   "r_y to eq. 17"], MM, "mm", "CoM estimate - " + verdict,
            os.path.join(out, "com_estimate.png"))
    print("wrote %s/{wrench,torque,tcp,com_estimate}.png" % out)
    return 0


if __name__ == "__main__":
    run(main, "plot_twin.py")
