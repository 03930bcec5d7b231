#!/usr/bin/python3
"""Plots a metric's per-cell mean against a sweep axis, with 95 % confidence bands.

    /usr/bin/python3 tools/plot_sweep.py RUN_DIR --metric NAME --x AXIS [--group AXIS]
                                         [--out FILE] [--all] [--logx]
    /usr/bin/python3 tools/plot_sweep.py RUN_DIR --list

RUN_DIR is a `wabench sweep` folder (config.json, trials.csv). A cell is one combination of the
grid axes' values; its mean and 95 % interval (Student t, sample std; none for n = 1) are
computed as in summary.json, which counts every trial: --all reproduces it. Trials whose status
is not ok are left out unless --all. One line per value of --group; grid axes named neither by
--x nor by --group split the lines further. Metrics in metres are drawn in mm, kilograms in g.
Default output: RUN_DIR/plots/<metric>_vs_<x>[_by_<group>].png.
Exit codes: 0 done, 2 bad input (the message names the metric or axis and lists what exists).
"""

import argparse
import json
import math
import os
import re
import sys

from wabench_plotting import InputError, import_pyplot, read_csv, read_json, run

np, plt = import_pyplot("plot_sweep.py")

FIXED = ["index", "cell", "replicate", "seed"]


# ----------------------------------------------------------------------------- statistics

def _betacf(a, b, x):
    """Continued fraction of the incomplete beta function (Lentz)."""
    tiny = 1e-300
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return h


def _betainc(a, b, x):
    """Regularized incomplete beta I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbeta = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b)
    front = math.exp(lbeta + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def t_cdf(t, dof):
    tail = 0.5 * _betainc(dof / 2.0, 0.5, dof / (dof + t * t))
    return 1.0 - tail if t >= 0 else tail


def t_quantile(p, dof):
    """Student t quantile by bisection on the CDF (no scipy in the Debian base set)."""
    lo, hi = 0.0, 1.0
    while t_cdf(hi, dof) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def mean_ci(values):
    """(n, mean, low, high) of the finite values; low/high NaN for n < 2."""
    v = np.array([x for x in values if math.isfinite(x)])
    n = v.size
    if n == 0:
        return 0, math.nan, math.nan, math.nan
    m = float(v.mean())
    if n == 1:
        return 1, m, math.nan, math.nan
    half = t_quantile(0.975, n - 1) * float(v.std(ddof=1)) / math.sqrt(n)
    return n, m, m - half, m + half


# ----------------------------------------------------------------------------- reading

def read_trials(run_dir):
    path = os.path.join(run_dir, "trials.csv")
    header, body = read_csv(path, FIXED + ["status"])
    return path, header, body


def read_axes(run_dir, axis_columns):
    """{axis column: (kind, grid values or None)} from config.json's axes."""
    path = os.path.join(run_dir, "config.json")
    config = read_json(path)
    kinds = {}
    for axis in config.get("axes", []):
        if "latin_hypercube" in axis:
            for d in axis["latin_hypercube"]:
                kinds[d["path"]] = ("latin_hypercube", None)
            continue
        name = (axis.get("paths") or [axis.get("path")])[0]
        for kind in ("values", "uniform", "log_uniform", "normal"):
            if kind in axis:
                kinds[name] = ("grid" if kind == "values" else kind,
                               axis[kind] if kind == "values" else None)
    for c in axis_columns:
        if c not in kinds:
            raise InputError("%s: trials.csv has axis column %s that config.json's axes lack"
                             % (path, c))
    return kinds


def number(text):
    return float(text) if text != "" else math.nan


# ----------------------------------------------------------------------------- units

UNIT_TOKENS = {"m", "s", "s2", "N", "Nm", "kg", "g", "rad", "deg", "Hz", "per", "sqrt"}


def metric_unit(name):
    """(scale, unit) from a name's unit suffix: lengths in mm, masses in g, others as named."""
    tokens = name.split("_")
    k = len(tokens)
    while k > 1 and tokens[k - 1] in UNIT_TOKENS:
        k -= 1
    unit = tokens[k:]
    if unit == ["m"]:
        return 1000.0, "mm"
    if unit == ["kg"]:
        return 1000.0, "g"
    if unit:
        return 1.0, " ".join(unit).replace(" per ", "/").replace("s2", "s^2")
    if name == "balanced" or name.endswith("_balanced"):
        return 1.0, "rate"
    return 1.0, ""


def axis_unit(path):
    """(scale, unit) of a config path from its last key ("...stiffness_N_per_m[0]": N/m)."""
    return metric_unit(re.sub(r"\[\d+\]$", "", path.split(".")[-1]))


def axis_label(path):
    scale, unit = axis_unit(path)
    return path + (" (%s)" % unit if unit else ""), scale


def value_text(v, scale=1.0):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return json.dumps(v)
    return "%g" % (v * scale)


def value_with_unit(axis, v):
    scale, unit = axis_unit(axis)
    numeric = isinstance(v, (int, float)) and not isinstance(v, bool)
    return value_text(v, scale) + (" " + unit if numeric and unit else "")


def sanitize(s):
    return re.sub(r"[^A-Za-z0-9_-]+", "_", s).strip("_")


# ----------------------------------------------------------------------------- main

def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_dir", metavar="RUN_DIR")
    ap.add_argument("--metric", metavar="NAME", help="a metric column of trials.csv")
    ap.add_argument("--x", metavar="AXIS", help="grid axis (config path) on the x axis")
    ap.add_argument("--group", metavar="AXIS", help="grid axis drawn as one line per value")
    ap.add_argument("--out", metavar="FILE", help="PNG to write")
    ap.add_argument("--all", action="store_true", help="include trials whose status is not ok")
    ap.add_argument("--logx", action="store_true", help="logarithmic x axis (numeric axes)")
    ap.add_argument("--list", action="store_true", help="print the axes and metrics, then exit")
    args = ap.parse_args(argv)
    if not os.path.isdir(args.run_dir):
        raise InputError("%s: no such folder" % args.run_dir)

    trials_path, header, rows = read_trials(args.run_dir)
    status_i = header.index("status")
    axis_cols = header[len(FIXED):status_i]
    metrics = header[status_i + 1:]
    kinds = read_axes(args.run_dir, axis_cols)
    grid = [a for a in axis_cols if kinds[a][0] == "grid"]

    if args.list:
        print("axes (%s):" % trials_path)
        for a in axis_cols:
            kind, values = kinds[a]
            print("  %s  %s%s" % (a, kind, "  " + json.dumps(values) if values else ""))
        if not axis_cols:
            print("  (none: a single run)")
        print("metrics:")
        for m in metrics:
            print("  " + m)
        return 0

    avail_axes = "grid axes: %s" % (", ".join(grid) if grid else "none")
    if not args.metric:
        raise InputError("--metric is required; metrics: %s" % ", ".join(metrics))
    if args.metric not in metrics:
        raise InputError("%s: no metric %s; metrics: %s" % (trials_path, args.metric,
                                                           ", ".join(metrics)))
    if not args.x:
        raise InputError("--x is required; %s" % avail_axes)
    for opt, a in (("--x", args.x), ("--group", args.group)):
        if a is None:
            continue
        if a not in axis_cols:
            raise InputError("%s: no axis %s (%s %s); %s" % (trials_path, a, opt, a, avail_axes))
        if kinds[a][0] != "grid":
            raise InputError("%s %s is a %s axis, sampled per trial: per-cell means need a grid "
                             "axis; %s" % (opt, a, kinds[a][0], avail_axes))
    if args.group == args.x:
        raise InputError("--group must differ from --x (%s)" % args.x)

    col = {c: i for i, c in enumerate(header)}
    excluded = [r for r in rows if r[status_i] != "ok"]
    use = rows if args.all else [r for r in rows if r[status_i] == "ok"]
    if not use:
        raise InputError("%s: no trials%s" % (trials_path, "" if args.all else
                                              " with status ok (--all includes the others)"))

    # Cells: distinct combinations of the grid axes' values (canonical JSON text).
    canon = lambda text: json.dumps(json.loads(text), sort_keys=True)
    cells = {}
    for r in use:
        key = tuple(canon(r[col[a]]) for a in grid)
        cells.setdefault(key, []).append(number(r[col[args.metric]]))
    split = ([args.group] if args.group else []) + [a for a in grid if a not in (args.x,
                                                                                 args.group)]
    if len(split) > (1 if args.group else 0):
        print("note: lines split by %s" % ", ".join(split), file=sys.stderr)

    # x values in the config's order; numeric when every one is a number.
    x_order = [json.dumps(v, sort_keys=True) for v in kinds[args.x][1]]
    x_values = [json.loads(t) for t in x_order]
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in x_values)
    x_label, x_scale = axis_label(args.x)
    x_pos = {t: (json.loads(t) * x_scale if numeric else i) for i, t in enumerate(x_order)}

    lines = {}
    for key, values in cells.items():
        d = dict(zip(grid, key))
        lk = tuple(d[a] for a in split)
        lines.setdefault(lk, []).append((d[args.x], mean_ci(values)))
    scale, unit = metric_unit(args.metric)
    if all(n == 0 for pts in lines.values() for _, (n, _, _, _) in pts):
        raise InputError("%s: metric %s has no value in the selected trials" % (trials_path,
                                                                                args.metric))

    counts = {n for pts in lines.values() for _, (n, _, _, _) in pts}
    same_n = len(counts) == 1  # then the title says n once instead of a label per point
    # Legend names: the last key of each path when that is unambiguous.
    last = {a: a.split(".")[-1] for a in split}
    short = last if len(set(last.values())) == len(last) else {a: a for a in split}
    outside = len(lines) > 4  # many lines: the legend goes beside the axes, not over the data
    fig, ax = plt.subplots(figsize=(8, 5))
    line_keys = sorted(lines, key=lambda k: [next((i for i, v in enumerate(
        kinds[a][1]) if json.dumps(v, sort_keys=True) == t), 0) for a, t in zip(split, k)])
    width = 0.5 / max(1, len(line_keys))
    for li, lk in enumerate(line_keys):
        # Every grid value in order; a cell without values breaks the line rather than being
        # bridged.
        have = dict(lines[lk])
        pts = [(x_pos[x] + (0 if numeric else (li - (len(line_keys) - 1) / 2) * width),
                have.get(x, (0, math.nan, math.nan, math.nan))) for x in x_order]
        xs = np.array([p[0] for p in pts])
        n = np.array([p[1][0] for p in pts])
        m = np.array([p[1][1] for p in pts]) * scale
        lo = np.array([p[1][2] for p in pts]) * scale
        hi = np.array([p[1][3] for p in pts]) * scale
        label = ", ".join("%s = %s" % (short[a], value_with_unit(a, json.loads(t)))
                          for a, t in zip(split, lk)) or None
        color = "C%d" % (li % 10)
        # n = 1 has no interval: zero-length bars, no band.
        err = np.vstack([np.where(np.isfinite(lo), m - lo, 0), np.where(np.isfinite(hi),
                                                                       hi - m, 0)])
        if numeric:
            ax.plot(xs, m, "o-", color=color, label=label)
            ok = np.isfinite(lo)
            ax.fill_between(xs, np.where(ok, lo, m), np.where(ok, hi, m), color=color,
                            alpha=0.18, lw=0)
            # Bars too: a cell whose neighbours are empty has no band to show its interval.
            ax.errorbar(xs, m, yerr=err, fmt="none", ecolor=color, capsize=3, lw=0.8)
        else:
            ax.errorbar(xs, m, yerr=err, fmt="o", color=color, capsize=5, label=label)
        for xi, mi, ni in zip(xs, m, n):
            if ni == 0 or same_n:
                continue
            ax.annotate("n=%d" % ni, (xi, mi), textcoords="offset points", xytext=(5, 4),
                        fontsize=7, color=color)
    if not numeric:
        ax.set_xticks(range(len(x_order)))
        ax.set_xticklabels([value_text(v) for v in x_values])
        ax.set_xlim(-0.6, len(x_order) - 0.4)
    else:
        if args.logx:
            ax.set_xscale("log")
            ax.minorticks_off()
        ticks = sorted(x_pos.values())  # ticks at the grid values
        ax.set_xticks(ticks)
        ax.set_xticklabels(["%g" % t for t in ticks])
    ax.set_xlabel(x_label)
    ax.set_ylabel(args.metric + (" (%s)" % unit if unit else ""))
    ax.grid(alpha=0.3)
    if any(line_keys) and line_keys != [()]:
        if outside:
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        else:
            ax.legend(fontsize=8, loc="best")
    note = ("all %d trials" % len(use)) if args.all else (
        "%d trials with status ok (%d excluded)" % (len(use), len(excluded)))
    if same_n:
        note += ", n = %d per cell" % next(iter(counts))
    ax.set_title("%s: per-cell mean, 95 %% CI (Student t; none for n = 1)\n%s"
                 % (os.path.basename(os.path.normpath(args.run_dir)), note), fontsize=10)
    if not outside:
        fig.tight_layout()  # else bbox_inches="tight" grows the canvas around the legend

    out = args.out or os.path.join(args.run_dir, "plots", "%s_vs_%s%s.png" % (
        sanitize(args.metric), sanitize(args.x),
        "_by_" + sanitize(args.group) if args.group else ""))
    if os.path.dirname(out):
        os.makedirs(os.path.dirname(out), exist_ok=True)
    fig.savefig(out, dpi=130, bbox_inches="tight")
    print("wrote %s" % out)
    return 0


if __name__ == "__main__":
    run(main, "plot_sweep.py")
