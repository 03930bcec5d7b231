#!/usr/bin/python3
"""Draws the paper's figures from one trial of a wabench run folder.

    /usr/bin/python3 tools/plot_trial.py RUN_DIR [--out DIR] [--trace FILE]

RUN_DIR holds config.json, trials.csv and trace.csv (`wabench run`) or trace_<index>.csv (a
sweep's trace_trials; --trace picks one). Writes into DIR (default RUN_DIR/plots/, for a sweep's
trace RUN_DIR/plots/trial_<index>/):
  com_estimate.png    CoM estimate x, y and z from the CoM window to the release, each with its
                      reported 2-sigma band, zoomed to the estimate (paper Fig. 4 top)
  tcp_tracking.png    TCP x vs the disturbance-free admittance trajectory (Fig. 4 bottom),
                      and the z deviation (the payload's sag)
  placement.png       x-z side view at the release (Figs. 5 and 7), Table 1's values
  stacking.png        per-layer x-z view and Table 2 (only when controller.placement.layers > 1)
Layer 0 is drawn in the first three, as the metrics of trials.csv are. Positions in mm.
Exit codes: 0 done, 2 bad input (the message names the file and the missing column or key).
"""

import argparse
import json
import math
import os
import re
import sys

from wabench_plotting import InputError, import_pyplot, read_csv, read_json, run

np, plt = import_pyplot("plot_trial.py")
from matplotlib.colors import to_rgba  # noqa: E402 (after the Agg backend is chosen)
from matplotlib.patches import Rectangle  # noqa: E402

MM = 1000.0


# ----------------------------------------------------------------------------- reading

def number(text):
    return float(text) if text != "" else math.nan


def read_trace(path, columns, text_columns=("phase",)):
    """The named columns of a trace as float arrays (text columns as lists of str)."""
    header, body = read_csv(path, list(columns) + list(text_columns))
    if not body:
        raise InputError("%s: no data rows" % path)
    out = {}
    for c in columns:
        i = header.index(c)
        out[c] = np.array([number(r[i]) for r in body])
    for c in text_columns:
        i = header.index(c)
        out[c] = [r[i] for r in body]
    return out


def path_tokens(path):
    """'a.b[2].c' -> ['a', 'b', 2, 'c'] (the sweep's config-path syntax)."""
    tokens = []
    for part in path.split("."):
        m = re.fullmatch(r"([^\[\]]*)((?:\[\d+\])*)", part)
        if not m:
            raise InputError("bad config path %r" % path)
        if m.group(1):
            tokens.append(m.group(1))
        tokens += [int(i) for i in re.findall(r"\[(\d+)\]", m.group(2))]
    return tokens


def json_get(config, path, where):
    node = config
    for t in path_tokens(path):
        try:
            node = node[t]
        except (KeyError, IndexError, TypeError):
            raise InputError("%s: missing key %s" % (where, path))
    return node


def json_set(config, path, value, where):
    tokens = path_tokens(path)
    parent = json_get(config, ".".join(str(t) for t in tokens[:-1]), where) if len(tokens) > 1 \
        else config
    try:
        parent[tokens[-1]]
    except (KeyError, IndexError, TypeError):
        raise InputError("%s: missing key %s" % (where, path))
    parent[tokens[-1]] = value


def trial_config(config, header, row, where):
    """The trial's effective config: a sweep's base with the row's axis values applied."""
    if "base" not in config:
        return config  # wabench run writes the resolved trial config itself
    base = json.loads(json.dumps(config["base"]))
    for axis in config.get("axes", []):
        dims = axis["latin_hypercube"] if "latin_hypercube" in axis else [axis]
        for d in dims:
            paths = d.get("paths") or [d.get("path")]
            if paths[0] not in header:
                raise InputError("%s: missing axis column %s" % (where, paths[0]))
            value = json.loads(row[header.index(paths[0])])
            for p in paths:
                json_set(base, p, value, os.path.join(os.path.dirname(where), "config.json"))
    return base


def pick_trace(run_dir, trace_arg):
    """The trace file and its trial index (None: trials.csv must have one row)."""
    if trace_arg:
        path = trace_arg if os.path.isfile(trace_arg) else os.path.join(run_dir, trace_arg)
        if not os.path.isfile(path):
            raise InputError("%s: no such file" % trace_arg)
    elif os.path.isfile(os.path.join(run_dir, "trace.csv")):
        path = os.path.join(run_dir, "trace.csv")
    else:
        traces = sorted((f for f in os.listdir(run_dir) if re.fullmatch(r"trace_\d+\.csv", f)),
                        key=lambda f: int(f[6:-4]))
        if not traces:
            raise InputError("%s: no trace.csv or trace_<index>.csv (a sweep writes traces only "
                             "for the trials its trace_trials names)" % run_dir)
        if len(traces) > 1:
            raise InputError("%s: several traces (%s): pick one with --trace"
                             % (run_dir, ", ".join(traces)))
        path = os.path.join(run_dir, traces[0])
    m = re.fullmatch(r"trace_(\d+)\.csv", os.path.basename(path))
    return path, (int(m.group(1)) if m else None)


# ----------------------------------------------------------------------------- helpers

def first(mask):
    idx = np.flatnonzero(mask)
    return int(idx[0]) if idx.size else None


def fmt_mm(v):
    return "n/a" if not math.isfinite(v) else "%.2f mm" % (v * MM)


def save(fig, out_dir, name):
    path = os.path.join(out_dir, name)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print("wrote %s" % path)


def block_rect(center_x, center_z, size, **kw):
    return Rectangle(((center_x - size[0] / 2) * MM, (center_z - size[2] / 2) * MM),
                     size[0] * MM, size[2] * MM, **kw)


def draw_support(ax, scene, z_low):
    """Bar (standing on the table top) and the table top, in mm."""
    cx = scene["bar_center_xy_base_m"][0]
    w = scene["bar_width_m"]
    top = scene["bar_top_z_m"]
    floor = scene.get("table_top_z_m", min(top - 0.03, z_low))
    ax.add_patch(Rectangle(((cx - w / 2) * MM, floor * MM), w * MM, (top - floor) * MM,
                           facecolor="0.55", edgecolor="0.2", zorder=1, label="support bar"))
    ax.axhspan((floor - 0.02) * MM, floor * MM, facecolor="0.85", edgecolor="none", zorder=0)
    return floor


# ----------------------------------------------------------------------------- figures

def mark_phases(ax, tr, sl):
    """Thin lines and names at the task's phase changes inside the plotted interval."""
    t = tr["time_s"][sl]
    phases = tr["phase"][sl]
    for i in range(len(phases)):
        if i == 0 or phases[i] != phases[i - 1]:
            ax.axvline(t[i], color="0.5", lw=0.5, ls="-", zorder=0)
            ax.text(t[i], 1.0, " " + phases[i], transform=ax.get_xaxis_transform(), rotation=90,
                    va="top", ha="right", fontsize=7, color="0.35")


def plot_com(tr, sl, window, release_t, end_label, metrics, title, out_dir):
    t = tr["time_s"][sl]
    estimating = tr["com_samples"][sl] > 0
    in_window = estimating & (t >= window[0]) & (t < window[1])
    # The axis is zoomed to the estimate once it has half the window's samples: the single
    # sample's spread and the reference before the grasp would flatten it.
    settled = estimating & (t >= 0.5 * (window[0] + window[1]))
    fig, axes = plt.subplots(3, 1, figsize=(8, 8.4), sharex=True)
    for ax, c in zip(axes, "xyz"):
        ax.axvspan(window[0], window[1], color="tab:blue", alpha=0.08, label="CoM window")
        batch = np.where(estimating, tr["com_batch_%s_m" % c][sl], np.nan) * MM
        std = np.where(estimating, tr["com_std_%s_m" % c][sl], np.nan) * MM
        if c != "z":
            # The single-sample estimate is shown only while it feeds the window (frozen after).
            sample = np.where(in_window, tr["com_sample_%s_m" % c][sl], np.nan) * MM
            ax.plot(t, sample, color="0.6", lw=0.5, alpha=0.6,
                    label="single-sample (f x tau)/|f|^2")
        ax.fill_between(t, batch - 2.0 * std, batch + 2.0 * std, color="tab:blue", alpha=0.18,
                        lw=0, label="reported 2 sigma")
        ax.plot(t, batch, color="tab:blue", lw=1.6, label="batch estimate (eq. 15)")
        if c != "z":
            ax.plot(t, np.where(estimating, tr["com_filtered_%s_m" % c][sl], np.nan) * MM,
                    color="tab:red", lw=1.2, label="filtered estimate")
        true = tr["true_com_%s_m" % c][sl] * MM
        ax.plot(t, true, color="tab:green", lw=1.4, ls="--", label="reference (true r)")
        vals = np.concatenate([batch[settled], (batch + 2.0 * std)[settled],
                               (batch - 2.0 * std)[settled], true[settled]])
        vals = vals[np.isfinite(vals)]
        if vals.size:
            lo, hi = vals.min(), vals.max()
            pad = max(0.5, 0.15 * (hi - lo))
            ax.set_ylim(lo - pad, hi + pad)
        unobserved = " (unobservable)" if not np.isfinite(std[settled]).any() else ""
        ax.set_ylabel("CoM offset r_%s (mm)%s" % (c, unobserved))
        ax.grid(alpha=0.3)
        ax.axvline(release_t, color="k", lw=0.8, ls=":")
    mark_phases(axes[0], tr, sl)
    axes[0].legend(loc="lower right", fontsize=8, ncol=2)
    axes[0].set_title(title, fontsize=10)
    rmse = metrics["trace_com_x_rmse_m"]
    axes[0].text(0.01, 0.03, "x RMSE %s (trials.csv com_x_rmse_m %s)"
                 % (fmt_mm(rmse), fmt_mm(metrics["com_x_rmse_m"])),
                 transform=axes[0].transAxes, va="bottom", fontsize=8,
                 bbox=dict(facecolor="white", alpha=0.8, edgecolor="0.7"))
    axes[2].set_xlabel("controller time (s); shaded: CoM window, dotted: " + end_label)
    fig.tight_layout()
    save(fig, out_dir, "com_estimate.png")


def plot_tcp(tr, sl, window, release_t, end_label, metrics, title, out_dir):
    t = tr["time_s"][sl]
    x = tr["tcp_x_m"][sl] * MM
    ideal = tr["p_ideal_x_m"][sl] * MM
    dz = (tr["tcp_z_m"][sl] - tr["p_ideal_z_m"][sl]) * MM
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True,
                             gridspec_kw=dict(height_ratios=[2, 1, 1]))
    for ax in axes:
        ax.axvspan(window[0], window[1], color="tab:blue", alpha=0.08)
        ax.axvline(release_t, color="k", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    for ax in axes[1:]:
        ax.axhline(0.0, color="k", lw=0.6)
    axes[0].plot(t, x, color="tab:blue", lw=2.0, label="TCP (actual)")
    axes[0].plot(t, ideal, color="tab:green", lw=1.2, ls="--",
                 label="ideal admittance (F = 0)")
    mark_phases(axes[0], tr, sl)
    axes[0].set_ylabel("TCP x (mm)")
    axes[0].legend(loc="center right", fontsize=8)
    axes[0].set_title(title, fontsize=10)
    axes[1].plot(t, x - ideal, color="tab:purple", lw=1.0)
    axes[1].set_ylabel("TCP x - ideal (mm)")
    axes[1].set_title("RMSE %s (trials.csv tcp_x_rmse_m %s)"
                      % (fmt_mm(metrics["trace_tcp_x_rmse_m"]), fmt_mm(metrics["tcp_x_rmse_m"])),
                      loc="left", fontsize=8)
    # z: the payload's sag that the eq. 9 compensation removes (transport_sag_m).
    axes[2].plot(t, dz, color="tab:brown", lw=1.0)
    axes[2].set_ylabel("TCP z - ideal (mm)")
    axes[2].set_title("largest sag in transport (after the estimation windows): trials.csv "
                      "transport_sag_m %s" % fmt_mm(metrics["transport_sag_m"]), loc="left",
                      fontsize=8)
    axes[2].set_xlabel("controller time (s); shaded: CoM window, dotted: " + end_label)
    fig.tight_layout()
    save(fig, out_dir, "tcp_tracking.png")


def plot_placement(tr, rel, cfg, row, title, out_dir):
    scene = cfg["scene"]
    size = scene["payload"]["size_m"]
    c_block = block_offset(cfg, 0)
    nominal = cfg["controller"]["task"]["waypoints"]["place_m"]
    line_x = scene["bar_center_xy_base_m"][0]
    g = lambda k: tr[k][rel]
    tcp = np.array([g("tcp_x_m"), g("tcp_y_m"), g("tcp_z_m")])
    com = np.array([g("payload_com_x_m"), g("payload_com_y_m"), g("payload_com_z_m")])
    r = np.array([g("true_com_x_m"), g("true_com_y_m"), g("true_com_z_m")])
    cmd = np.array([g("place_cmd_x_m"), g("place_cmd_y_m"), g("place_cmd_z_m")])
    ideal = np.array([nominal[0] - r[0], nominal[1] - r[1], cmd[2]])  # eq. 17 with the true r
    # Block axes stay base-aligned in transport (Assumption 1): centre = CoM - offset.
    centre = com - c_block
    ideal_centre = ideal + (centre - tcp)

    fig = plt.figure(figsize=(12, 8.6))
    gs = fig.add_gridspec(2, 3, height_ratios=[1.25, 1], width_ratios=[1, 1, 1.05])
    ax = fig.add_subplot(gs[0, :])
    zl = fig.add_subplot(gs[1, 0])
    zr = fig.add_subplot(gs[1, 1])
    tx = fig.add_subplot(gs[1, 2])
    tx.axis("off")
    for a in (ax, zl, zr):
        draw_support(a, scene, centre[2] - size[2])
        a.add_patch(block_rect(ideal_centre[0], ideal_centre[2], size, fill=False,
                               edgecolor="tab:green", ls="--", lw=1.2, zorder=3,
                               label="desired block (ideal corrected release)"))
        a.add_patch(block_rect(centre[0], centre[2], size, facecolor=to_rgba("tab:red", 0.12),
                               edgecolor="tab:red", lw=1.4, zorder=3, label="block at release"))
        a.axvline(line_x * MM, color="tab:blue", ls="--", lw=1.0, zorder=2,
                  label="equilibrium line (bar centre)")
        a.plot(line_x * MM, scene["bar_top_z_m"] * MM, "x", color="tab:blue", ms=9, mew=2,
               zorder=5, label="equilibrium point")
        a.plot(nominal[0] * MM, nominal[2] * MM, "+", color="k", ms=11, mew=1.6, zorder=5,
               label="nominal place point")
        a.plot(ideal[0] * MM, ideal[2] * MM, "o", mfc="none", mec="tab:green", ms=9, mew=1.6,
               zorder=5, label="ideal corrected TCP (true r)")
        a.plot(cmd[0] * MM, cmd[2] * MM, "D", mfc="none", mec="tab:purple", ms=7, mew=1.4,
               zorder=6, label="commanded release (place_cmd)")
        a.plot(tcp[0] * MM, tcp[2] * MM, "o", color="tab:red", ms=5, zorder=7,
               label="TCP at release")
        a.plot(com[0] * MM, com[2] * MM, "o", mfc="gold", mec="k", ms=8, zorder=7,
               label="true CoM at release")
        a.grid(alpha=0.25)
        a.set_xlabel("base x (mm)")
        a.set_ylabel("base z (mm)")
    ax.annotate("", xy=(com[0] * MM, com[2] * MM), xytext=(tcp[0] * MM, tcp[2] * MM),
                arrowprops=dict(arrowstyle="->", color="k", lw=1.0), zorder=8)
    ax.text((tcp[0] + com[0]) / 2 * MM, (max(tcp[2], com[2]) + 0.004) * MM,
            "r = (%.1f, %.1f, %.1f) mm" % tuple(r * MM), ha="center", fontsize=8)
    xs = [centre[0] - size[0] / 2, centre[0] + size[0] / 2, ideal_centre[0] - size[0] / 2,
          ideal_centre[0] + size[0] / 2, line_x, nominal[0]]
    ax.set_xlim((min(xs) - 0.03) * MM, (max(xs) + 0.03) * MM)
    ax.set_ylim((scene.get("table_top_z_m", scene["bar_top_z_m"] - 0.03) - 0.01) * MM,
                (max(centre[2], ideal_centre[2], nominal[2]) + size[2]) * MM)
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(loc="upper left", fontsize=7, ncol=3, framealpha=0.9)
    ax.set_title(title, fontsize=10)

    # Zoom at the line: where the true CoM is against the bar.
    margin = max(scene["bar_width_m"], 0.008)
    zl.set_xlim((min(line_x, com[0]) - margin) * MM, (max(line_x, com[0]) + margin) * MM)
    zl.set_ylim((scene["bar_top_z_m"] - 0.01) * MM, (com[2] + 0.012) * MM)
    zl.set_aspect("equal", adjustable="box")
    zl.annotate("", xy=(com[0] * MM, (com[2] + 0.005) * MM),
                xytext=(line_x * MM, (com[2] + 0.005) * MM),
                arrowprops=dict(arrowstyle="<->", lw=0.9, shrinkA=0, shrinkB=0))
    zl.text((line_x + com[0]) / 2 * MM, (com[2] + 0.0065) * MM, "release_com_to_line %s"
            % fmt_mm(number(row["release_com_to_line_m"])), ha="center", va="bottom", fontsize=8)
    zl.set_title("at the equilibrium line: true CoM x - line = %+.2f mm"
                 % ((com[0] - line_x) * MM), fontsize=9)
    # Zoom at the release point: commanded and actual TCP, and the ideal one when near.
    far = np.hypot(*(ideal - cmd)[[0, 2]]) > 0.02
    pts = np.array([tcp, cmd] if far else [tcp, cmd, ideal])
    mid = (pts.min(axis=0) + pts.max(axis=0)) / 2
    half = max(0.004, (pts.max(axis=0) - pts.min(axis=0))[[0, 2]].max() * 0.7)
    zr.set_xlim((mid[0] - half) * MM, (mid[0] + half) * MM)
    zr.set_ylim((mid[2] - half) * MM, (mid[2] + half) * MM)
    zr.set_aspect("equal", adjustable="box")
    zr.set_title("at the release point" + (" (ideal corrected TCP %.1f mm away, off view)"
                                            % (np.hypot(*(ideal - cmd)[:2]) * MM) if far else ""),
                 fontsize=9)

    table = [
        ("target equilibrium point (x, y)", (line_x, scene["bar_center_xy_base_m"][1])),
        ("nominal place point (x, y)", (nominal[0], nominal[1])),
        ("ideal correction -r (x, y)", (-r[0], -r[1])),
        ("ideal corrected TCP (x, y)", (ideal[0], ideal[1])),
        ("commanded TCP release (x, y)", (cmd[0], cmd[1])),
        ("actual TCP at release (x, y)", (tcp[0], tcp[1])),
    ]
    lines = ["%-31s (%8.2f, %7.2f) mm" % (k, v[0] * MM, v[1] * MM) for k, v in table]
    lines += ["correction-command error  %s" % fmt_mm(number(row["correction_command_error_m"])),
              "release error / execution %s / %s" % (fmt_mm(number(row["release_error_m"])),
                                                     fmt_mm(number(row["execution_error_m"]))),
              "release_com_to_line       %s" % fmt_mm(number(row["release_com_to_line_m"])),
              "balanced after settling   %s" % ("yes" if row["balanced"] == "1" else "no")]
    tx.text(0.0, 1.0, "\n".join(lines), transform=tx.transAxes, va="top", ha="left",
            family="monospace", fontsize=7.2, bbox=dict(facecolor="white", edgecolor="0.7"))
    fig.tight_layout()
    save(fig, out_dir, "placement.png")


def block_offset(cfg, layer):
    """com_offset_block_m of layer n's block: trial.objects[n], the last listed, or the scene's."""
    objects = cfg.get("trial", {}).get("objects", [])
    if objects:
        return np.array(objects[min(layer, len(objects) - 1)]["com_offset_block_m"], float)
    return np.array(cfg["scene"]["payload"]["com_offset_block_m"], float)


def plot_stacking(cfg, row, header, title, out_dir, trials_path):
    scene = cfg["scene"]
    place = cfg["controller"]["placement"]
    layers = int(place["layers"])
    h = place["layer_height_m"]
    size = scene["payload"]["size_m"]
    nominal_x = cfg["controller"]["task"]["waypoints"]["place_m"][0]
    line_x = scene["bar_center_xy_base_m"][0]
    names = ["actual_com_x_m", "estimated_com_x_m", "implemented_com_x_m", "balanced"]
    cols = ["layer%d_%s" % (n, k) for n in range(layers) for k in names]
    missing = [c for c in cols if c not in header]
    if missing:
        raise InputError("%s: missing column%s %s" % (trials_path, "s" if len(missing) > 1
                                                      else "", ", ".join(missing)))
    val = lambda n, k: number(row["layer%d_%s" % (n, k)])

    fig = plt.figure(figsize=(12, 8.4))
    gs = fig.add_gridspec(2, 2, width_ratios=[1, 1.1], height_ratios=[1.25, 1])
    ax = fig.add_subplot(gs[0, :])
    bx = fig.add_subplot(gs[1, 0])
    tx = fig.add_subplot(gs[1, 1])
    tx.axis("off")
    floor = draw_support(ax, scene, scene["bar_top_z_m"] - 0.03)
    ax.axvline(line_x * MM, color="tab:blue", ls="--", lw=1.0, label="equilibrium line")
    xs = [line_x]
    skipped = []
    for n in range(layers):
        actual, implemented = val(n, "actual_com_x_m"), val(n, "implemented_com_x_m")
        if not (math.isfinite(actual) and math.isfinite(implemented)):
            skipped.append(n)
            continue
        # Table 2: implemented = x_nominal - x_TCP at release, so x_TCP = x_nominal - implemented
        # and the CoM lands at x_TCP + actual.
        tcp_x = nominal_x - implemented
        com_x = tcp_x + actual
        off = block_offset(cfg, n)
        bottom = scene["bar_top_z_m"] + n * h
        cz = bottom + size[2] / 2
        ok = row["layer%d_balanced" % n] == "1"
        ax.add_patch(block_rect(com_x - off[0], cz, size, facecolor=to_rgba(
                                "tab:orange" if ok else "tab:red", 0.25), edgecolor="k", lw=1.0,
                                label="block (balanced)" if ok and n == 0 else None))
        ax.plot(com_x * MM, (cz + off[2]) * MM, "o", color="tab:green", mec="k", ms=8, zorder=5,
                label="true CoM at release" if n == 0 else None)
        ax.plot(tcp_x * MM, cz * MM, "o", color="tab:red", ms=4, zorder=5,
                label="TCP at release" if n == 0 else None)
        ax.text((com_x - off[0] + size[0] / 2) * MM + 4, cz * MM,
                "layer %d: CoM %+.2f mm\nfrom the line%s" % (n, (com_x - line_x) * MM,
                                                           "" if ok else " (toppled)"),
                va="center", fontsize=8)
        xs += [com_x - off[0] - size[0] / 2, com_x - off[0] + size[0] / 2]
    ax.set_xlim((min(xs) - 0.02) * MM, (max(xs) + 0.13) * MM)
    ax.set_ylim((floor - 0.01) * MM, (scene["bar_top_z_m"] + layers * h + 0.045) * MM)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("base x (mm)")
    ax.set_ylabel("base z (mm)")
    ax.grid(alpha=0.25)
    ax.legend(loc="upper center", fontsize=8, ncol=5)
    ax.set_title(title + "; layer n drawn resting at n h, h = %.0f mm" % (h * MM), fontsize=10)
    if skipped:
        ax.text(0.99, 0.02, "not released: layer %s" % ", ".join(map(str, skipped)),
                transform=ax.transAxes, ha="right", fontsize=8, color="tab:red")

    # Table 2 (CoM x relative to the TCP) and the differences to the actual CoM, where the
    # sub-millimetre agreement is visible.
    idx = np.arange(layers)
    est = np.array([val(n, "estimated_com_x_m") - val(n, "actual_com_x_m") for n in idx]) * MM
    imp = np.array([val(n, "implemented_com_x_m") - val(n, "actual_com_x_m") for n in idx]) * MM
    bx.bar(idx - 0.18, est, 0.36, color="tab:orange", label="estimated - actual")
    bx.bar(idx + 0.18, imp, 0.36, color="tab:red", label="implemented - actual")
    bx.axhline(0.0, color="k", lw=0.6)
    bx.set_xticks(idx)
    bx.set_xticklabels(["layer %d" % n for n in idx])
    bx.set_ylabel("CoM x difference (mm)")
    bx.grid(alpha=0.3, axis="y")
    bx.legend(fontsize=8, loc="best")
    cells = [["%d" % n] + ["%.2f" % (val(n, k) * MM) for k in names[:3]] +
             [("yes" if row["layer%d_balanced" % n] == "1" else "no")] for n in idx]
    tab = tx.table(cellText=cells, colLabels=["layer", "actual", "estimated", "implemented",
                                              "balanced"],
                   loc="upper center", cellLoc="center")
    tab.auto_set_font_size(False)
    tab.set_fontsize(9)
    tab.scale(1.0, 1.6)
    tx.set_title("Table 2: CoM x relative to the TCP (mm)\nimplemented = x_nominal - x_TCP at "
                 "release", fontsize=9)
    bx.set_title("estimate and implemented placement vs the true CoM", fontsize=9)
    fig.tight_layout()
    save(fig, out_dir, "stacking.png")


# ----------------------------------------------------------------------------- main

TRACE_COLUMNS = [
    "time_s", "layer", "com_samples",
    "com_batch_x_m", "com_batch_y_m", "com_batch_z_m", "com_filtered_x_m", "com_filtered_y_m",
    "com_std_x_m", "com_std_y_m", "com_std_z_m",
    "com_sample_x_m", "com_sample_y_m", "true_com_x_m", "true_com_y_m", "true_com_z_m",
    "tcp_x_m", "tcp_y_m", "tcp_z_m", "p_ideal_x_m", "p_ideal_z_m",
    "payload_com_x_m", "payload_com_y_m", "payload_com_z_m",
    "place_cmd_x_m", "place_cmd_y_m", "place_cmd_z_m",
]
TRIALS_COLUMNS = ["index", "status", "com_x_rmse_m", "tcp_x_rmse_m", "correction_command_error_m",
                  "release_error_m", "execution_error_m", "release_com_to_line_m", "balanced",
                  "transport_sag_m"]
CONFIG_KEYS = ["scene.bar_center_xy_base_m", "scene.bar_width_m", "scene.bar_top_z_m",
               "scene.payload.size_m", "scene.payload.com_offset_block_m",
               "controller.task.waypoints.place_m", "controller.placement.layers",
               "controller.placement.layer_height_m"]


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", metavar="RUN_DIR")
    ap.add_argument("--out", metavar="DIR", help="output folder (default RUN_DIR/plots)")
    ap.add_argument("--trace", metavar="FILE", help="trace_<index>.csv of a sweep folder")
    args = ap.parse_args(argv)
    run_dir = args.run_dir
    if not os.path.isdir(run_dir):
        raise InputError("%s: no such folder" % run_dir)

    config_path = os.path.join(run_dir, "config.json")
    trials_path = os.path.join(run_dir, "trials.csv")
    config = read_json(config_path)
    header, rows = read_csv(trials_path, TRIALS_COLUMNS)
    trace_path, index = pick_trace(run_dir, args.trace)
    if index is None:
        if len(rows) != 1:
            raise InputError("%s: %d rows for one trace.csv (expected one)" % (trials_path,
                                                                               len(rows)))
        row = rows[0]
    else:
        match = [r for r in rows if r[header.index("index")] == str(index)]
        if not match:
            raise InputError("%s: no row with index %d (for %s)" % (trials_path, index,
                                                                   trace_path))
        row = match[0]
    cfg = trial_config(config, header, row, trials_path)
    for k in CONFIG_KEYS:
        json_get(cfg, k, config_path + (" (base)" if "base" in config else ""))
    rowd = dict(zip(header, row))
    tr = read_trace(trace_path, TRACE_COLUMNS)

    # A sweep's traces each get a folder, so plotting two does not overwrite the first.
    out_dir = args.out or os.path.join(run_dir, "plots", *(["trial_%d" % index]
                                                          if index is not None else []))
    os.makedirs(out_dir, exist_ok=True)
    title = "%s, trial %s (seed %s), status %s" % (
        os.path.basename(os.path.normpath(run_dir)), rowd["index"], rowd.get("seed", "?"),
        rowd["status"])

    phase = np.array(tr["phase"])
    layer0 = tr["layer"] == 0
    start = first(layer0 & (phase == "com_window"))
    rel = first(layer0 & (phase == "release"))
    if start is None:
        raise InputError("%s: layer 0 never reached phase com_window (status %s)"
                         % (trace_path, rowd["status"]))
    end = rel if rel is not None else len(phase) - 1
    sl = slice(start, end + 1)  # as the metrics: the release step itself included
    w_end = first(layer0 & (np.arange(len(phase)) > start) & (phase != "com_window"))
    window = (tr["time_s"][start], tr["time_s"][w_end if w_end is not None else end])
    release_t = tr["time_s"][end]
    used = tr["com_samples"][sl] > 0
    metrics = {
        "com_x_rmse_m": number(rowd["com_x_rmse_m"]),
        "tcp_x_rmse_m": number(rowd["tcp_x_rmse_m"]),
        "transport_sag_m": number(rowd["transport_sag_m"]),
        "trace_com_x_rmse_m": float(np.sqrt(np.mean(
            (tr["com_batch_x_m"][sl][used] - tr["true_com_x_m"][sl][used]) ** 2)))
        if used.any() else math.nan,
        "trace_tcp_x_rmse_m": float(np.sqrt(np.mean(
            (tr["tcp_x_m"][sl][used] - tr["p_ideal_x_m"][sl][used]) ** 2)))
        if used.any() else math.nan,
    }
    if rel is None:
        print("note: %s has no release of layer 0 (status %s): drawn to the end of the trace, "
              "placement.png skipped" % (trace_path, rowd["status"]), file=sys.stderr)
    end_label = "release" if rel is not None else "end of trace (no release)"
    plot_com(tr, sl, window, release_t, end_label, metrics,
             title + "\nCoM offset from the TCP, base axes", out_dir)
    plot_tcp(tr, sl, window, release_t, end_label, metrics,
             title + "\nTCP during estimation and transport", out_dir)
    if rel is not None:
        plot_placement(tr, rel, cfg, rowd, title + "\nplacement geometry at the release "
                       "(layer 0, x-z side view)", out_dir)
    if int(cfg["controller"]["placement"]["layers"]) > 1:
        plot_stacking(cfg, rowd, header, title + "\nstacking (x-z view at the release)", out_dir,
                      trials_path)
    return 0


if __name__ == "__main__":
    run(main, "plot_trial.py")
