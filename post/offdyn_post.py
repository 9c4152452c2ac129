#!/usr/bin/env python3
"""offdyn post-processing: plots and the HTML report of a finished run.

Called by `offdyn plot` and `offdyn report` (and usable alone):
    offdyn_post.py plot RUN_DIR [--channels a,b] [--out DIR] [--ranges]
    offdyn_post.py report RUN_DIR
    offdyn_post.py rao CSV PNG
    offdyn_post.py limits LIMITS_CSV PNG --value hs_limit [--axes tp,heading]
It reads only the files a run leaves (timeseries.csv, summary.json,
static.json, ranges*.csv), never the engine. Exit codes as offdyn's:
0 done, 2 bad input (missing folder, unknown channel, missing matplotlib).
"""
import argparse
import base64
import difflib
import html
import json
import math
import os
import sys

APT = "apt-get install python3-matplotlib python3-numpy"


class Bad(Exception):
    """Bad input: the message is printed and the exit code is 2."""


def need_matplotlib():
    try:
        import matplotlib
        matplotlib.use("Agg")  # files only, no display
        import matplotlib.pyplot as plt
        import numpy  # noqa: F401
    except ImportError as e:
        raise Bad(f"plots need matplotlib and numpy ({e}); on Debian: {APT}")
    return plt


# ---------------------------------------------------------------- reading

def read_csv(path):
    """Header and float columns of a CSV of numbers. A run that failed or
    was killed may leave a last row cut short: rows of the wrong width are
    dropped, so partial results still plot."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = []
        for line in f:
            parts = line.strip().split(",")
            if len(parts) != len(header):
                continue
            try:
                rows.append([float(p) for p in parts])
            except ValueError:
                continue
    cols = {h: [r[j] for r in rows] for j, h in enumerate(header)}
    return header, cols


def read_ranges(path):
    """ranges.csv: line,kind,time,arc_length,QUANTITY... -> {line: {kind: {col: [..]}}}."""
    out = {}
    with open(path) as f:
        header = f.readline().strip().split(",")
        quantities = header[4:]
        for line in f:
            p = line.strip().split(",")
            if len(p) != len(header):
                continue
            name, kind = p[0], p[1]
            if kind not in ("min", "max"):
                kind = f"{kind} t={p[2]}" if kind != "static" else "static"
            d = out.setdefault(name, {}).setdefault(kind, {"arc_length": []})
            d["arc_length"].append(float(p[3]))
            for q, v in zip(quantities, p[4:]):
                d.setdefault(q, []).append(float(v))
    return quantities, out


def read_h5(path):
    """results.h5 (offdyn run --format hdf5): header and columns as read_csv gives them."""
    try:
        import h5py
    except ImportError as e:
        raise Bad(f"this run wrote results.h5 only, and reading it needs h5py ({e}); on Debian: "
                  "apt-get install python3-h5py")
    with h5py.File(path, "r") as f:
        header = ["time"] + list(f["channels"])  # in the order of the CSV columns
        cols = {"time": [float(v) for v in f["time"][:]]}
        for c in header[1:]:
            cols[c] = [float(v) for v in f["channels"][c][:]]
    return header, cols


def read_h5_ranges(path):
    """/ranges of results.h5 -> (quantities, {line: {kind: {col: [..]}}}) as read_ranges gives them; of
    a recurring kind (static, static_2, ...: a staged analysis) the last."""
    import h5py
    out, quantities = {}, []
    with h5py.File(path, "r") as f:
        if "ranges" not in f:
            return quantities, out
        for line, g in f["ranges"].items():
            s = [float(v) for v in g["arc_length"][:]]
            last = {}
            for name, snap in g.items():
                if name == "arc_length":
                    continue
                base, _, n = name.rpartition("_")
                kind, order = (base, int(n)) if n.isdigit() and base else (name, 1)
                if order >= last.get(kind, (0, None))[0]:
                    last[kind] = (order, snap)
            for kind, (_, snap) in last.items():
                label = kind if kind in ("min", "max", "static") else f"{kind} t={snap.attrs['time']:.10g}"
                d = {"arc_length": s}
                for q, v in snap.items():
                    d[q] = [float(x) for x in v[:]]
                    if q not in quantities:
                        quantities.append(q)
                out.setdefault(line, {})[label] = d
    return quantities, out


class Run:
    """The result files of one run directory."""

    def __init__(self, run_dir):
        if not os.path.isdir(run_dir):
            raise Bad(f"'{run_dir}' is not a run directory (no such folder); "
                      "give the --out folder of `offdyn run`")
        self.dir = run_dir
        self.summary = self._json("summary.json") or {}
        self.static = self._json("static.json")
        ts, h5 = os.path.join(run_dir, "timeseries.csv"), os.path.join(run_dir, "results.h5")
        if os.path.isfile(ts):
            self.header, self.cols = read_csv(ts)
        elif os.path.isfile(h5):  # a run with --format hdf5
            self.header, self.cols = read_h5(h5)
        else:
            self.header, self.cols = [], {}
        if not self.header:
            raise Bad(f"'{run_dir}' holds no timeseries.csv or results.h5: not the folder of an offdyn run")
        self.columns = [h for h in self.header if h != "time"]
        self.units = self.summary.get("units", {})
        self.ranges = {}
        for f in sorted(os.listdir(run_dir)):
            if f.startswith("ranges") and f.endswith(".csv"):
                self.ranges[f] = read_ranges(os.path.join(run_dir, f))
        if not self.ranges and not os.path.isfile(ts) and os.path.isfile(h5):
            quantities, lines = read_h5_ranges(h5)
            if lines:
                self.ranges["results.h5"] = (quantities, lines)
        self.case = self.summary.get("case", "")
        scene = self.summary.get("scene", "")
        self.name = os.path.splitext(os.path.basename(scene))[0] if scene else os.path.basename(
            os.path.normpath(run_dir))
        self.label = self.name + (f", case {self.case}" if self.case else "")

    def _json(self, name):
        p = os.path.join(self.dir, name)
        if not os.path.isfile(p):
            return None
        with open(p) as f:
            return json.load(f)

    def unit(self, channel):
        """Unit of a channel or column: summary.json's units are by channel
        ("load.position"); a column adds a component (".x")."""
        if channel in self.units:
            return self.units[channel]
        head = channel.rsplit(".", 1)[0]
        return self.units.get(head, "")

    def channels(self):
        """Channels in column order, each with its columns: "load.position"
        -> [load.position.x, .y, .z]; a scalar channel is its one column."""
        groups = {}
        for c in self.columns:
            head, _, comp = c.rpartition(".")
            vector = comp in ("x", "y", "z") and (head in self.units or not self.units)
            groups.setdefault(head if vector else c, []).append(c)
        return groups

    def extremes(self, column):
        """min, max, mean and the times of the extremes, from timeseries.csv."""
        t, v = self.cols["time"], self.cols[column]
        finite = [(x, ti) for x, ti in zip(v, t) if math.isfinite(x)]
        if not finite:
            return None
        lo = min(finite)
        hi = max(finite, key=lambda p: (p[0], -p[1]))  # the first time the maximum occurs
        return {"min": lo[0], "t_min": lo[1], "max": hi[0], "t_max": hi[1],
                "mean": sum(x for x, _ in finite) / len(finite)}


def pick(run, wanted):
    """The channels to plot: all, or those named (a channel or one column)."""
    groups = run.channels()
    if not wanted:
        return groups
    out = {}
    for w in wanted:
        if w in groups:
            out[w] = groups[w]
        elif w in run.columns:
            out[w] = [w]
        else:
            names = list(dict.fromkeys(list(groups) + run.columns))
            near = difflib.get_close_matches(w, names, n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(repr(n) for n in near)}?" if near else ""
            raise Bad(f"--channels: '{w}' is not a channel of this run{hint} "
                      f"(the run has: {', '.join(groups)})")
    return out


# ---------------------------------------------------------------- plotting

RANGE_QUANTITIES = ("tension", "bending_moment", "von_mises")


def safe(name):
    return "".join(c if c.isalnum() or c in "._-" else "_" for c in name)


def series_record(ax):
    """What the axes actually show (read back from matplotlib's lines), for
    plots.json: a test compares it with the CSV."""
    rec = []
    for ln in ax.get_lines():
        y = [float(v) for v in ln.get_ydata()]
        fin = [v for v in y if math.isfinite(v)]
        rec.append({"label": ln.get_label(), "points": len(y),
                    "min": min(fin) if fin else None, "max": max(fin) if fin else None,
                    "first": y[0] if y else None, "last": y[-1] if y else None})
    return rec


def plot_channel(plt, run, channel, columns, out_dir):
    fig, ax = plt.subplots(figsize=(8, 4.2), dpi=100)
    t = run.cols["time"]
    for c in columns:
        comp = c[len(channel) + 1:] if c != channel else c.rsplit(".", 1)[-1]
        ax.plot(t, run.cols[c], label=comp, linewidth=1.0, marker="o" if len(t) < 20 else None)  # few samples: seen
    unit = run.unit(channel)
    shown = columns[0] if len(columns) == 1 else channel  # one component of a vector: name it
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{shown} [{unit}]" if unit else shown)
    status = run.summary.get("status")
    ax.set_title(f"{shown}: {run.label}" + (" (failed run: partial results)" if status == "failed" else ""))
    ax.grid(True, alpha=0.3)
    if len(columns) > 1:
        ax.legend(loc="best")
    fig.tight_layout()
    path = os.path.join(out_dir, f"ts_{safe(channel)}.png")
    fig.savefig(path)
    rec = {"file": os.path.basename(path), "kind": "time", "channel": channel, "columns": columns,
           "unit": unit, "series": series_record(ax)}
    plt.close(fig)
    return rec


RANGE_UNITS = {"tension": "N", "bending_moment": "N m", "von_mises": "Pa", "curvature": "1/m", "torque": "N m"}


def plot_ranges(plt, run, out_dir):
    recs = []
    for _, (quantities, lines) in run.ranges.items():
        for line, kinds in lines.items():
            for q in RANGE_QUANTITIES:
                if q not in quantities:
                    continue
                fig, ax = plt.subplots(figsize=(8, 4.2), dpi=100)
                if "min" in kinds and "max" in kinds:
                    s = kinds["min"]["arc_length"]
                    ax.fill_between(s, kinds["min"][q], kinds["max"][q], color="tab:blue", alpha=0.25,
                                    label="min/max over the run")
                    ax.plot(s, kinds["min"][q], color="tab:blue", linewidth=0.8, label="min")
                    ax.plot(s, kinds["max"][q], color="tab:blue", linewidth=0.8, linestyle="--", label="max")
                if "static" in kinds:
                    ax.plot(kinds["static"]["arc_length"], kinds["static"][q], color="black", linewidth=1.5,
                            label="static")
                for k in kinds:
                    if k.startswith("end"):
                        ax.plot(kinds[k]["arc_length"], kinds[k][q], color="tab:red", linewidth=1.0, label=k)
                unit = run.unit(f"{line}.{q}") or RANGE_UNITS.get(q, "")
                ax.set_xlabel("arc length [m]")
                ax.set_ylabel(f"{q} [{unit}]")
                ax.set_title(f"{line}.{q} along the line: {run.label}")
                ax.grid(True, alpha=0.3)
                ax.legend(loc="best")
                fig.tight_layout()
                path = os.path.join(out_dir, f"range_{safe(line)}_{q}.png")
                fig.savefig(path)
                recs.append({"file": os.path.basename(path), "kind": "range", "channel": f"{line}.{q}",
                             "unit": unit, "series": series_record(ax)})
                plt.close(fig)
    return recs


def cmd_plot(run_dir, channels, out_dir, ranges_only):
    run = Run(run_dir)
    if ranges_only and not run.ranges:
        raise Bad(f"'{run_dir}' has no ranges.csv (nor ranges in results.h5): range graphs need a line in the scene")
    groups = {} if ranges_only else pick(run, channels)
    plt = need_matplotlib()
    out_dir = out_dir or os.path.join(run_dir, "plots")
    os.makedirs(out_dir, exist_ok=True)
    recs = [plot_channel(plt, run, ch, cols, out_dir) for ch, cols in groups.items()]
    if ranges_only or not channels:
        recs += plot_ranges(plt, run, out_dir)
    with open(os.path.join(out_dir, "plots.json"), "w") as f:
        json.dump({"run": run_dir, "rows": len(run.cols["time"]), "figures": recs}, f, indent=1)
    print(f"offdyn: wrote {len(recs)} figure(s) to {out_dir}/", file=sys.stderr)
    return run, out_dir, recs


# ---------------------------------------------------------------- report

def fmt(v):
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, dict)):
        return html.escape(json.dumps(v)) if v else "–"
    return html.escape(str(v))


def natural(name):
    """Sort key: "pipe.2.x" before "pipe.10.x"."""
    return [(0, int(p), "") if p.isdigit() else (1, 0, p) for p in name.split(".")]


def table(head, rows):
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    b = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in r) + "</tr>\n" for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>\n{b}</tbody></table>\n"


CSS = """body{font-family:sans-serif;margin:2em;max-width:70em;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}
th{background:#eee}td:first-child{text-align:left}img{max-width:100%;border:1px solid #ddd;margin:4px 0}
.failed{color:#b00;font-weight:bold}"""


def cmd_report(run_dir):
    run, plot_dir, recs = cmd_plot(run_dir, [], None, False)
    s = run.summary
    status = s.get("status", "unknown (no summary.json)")
    parts = [f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>offdyn report: {fmt(run.label)}</title>"
             f"<style>{CSS}</style></head><body>\n<h1>{fmt(run.label)}</h1>\n"]
    settings = [["scene", fmt(s.get("scene"))], ["case", fmt(run.case or "(base scene)")],
                ["status", f"<span class='{'failed' if status == 'failed' else ''}'>{fmt(status)}</span>"],
                ["output rows", fmt(s.get("rows"))], ["wall time [s]", fmt(s.get("wall_seconds"))]]
    for i, st in enumerate(s.get("stages", [])):
        settings.append([f"stage {i + 1} ({fmt(st.get('type'))})", fmt(st.get("solver"))])
    if "error" in s:
        settings.append(["error", f"<span class='failed'>{fmt(s['error'])}</span>"])
    for n in s.get("notes", []):
        settings.append(["note", fmt(n)])
    parts.append("<h2>Scene, case and solver settings</h2>\n" + table(["", ""], settings))

    rows = []
    stats = s.get("channels", {})
    # summary.json's statistics (docs/results.md): std always, the DAF after
    # a static stage, Tz and the most probable maximum in irregular seas.
    extra = [k for k in ("std", "daf", "upcrossing_period", "mpm_max") if any(k in (v or {}) for v in stats.values())]
    for c in run.columns:
        e = run.extremes(c)
        more = [fmt((stats.get(c) or {}).get(k)) for k in extra]
        if e is None:
            rows.append([fmt(c), fmt(run.unit(c))] + ["non-finite"] * 5 + more)
            continue
        rows.append([fmt(c), fmt(run.unit(c)), fmt(e["min"]), fmt(e["t_min"]), fmt(e["max"]), fmt(e["t_max"]),
                     fmt(e["mean"])] + more)
    names = {"std": "std", "daf": "DAF (max/static)", "upcrossing_period": "up-crossing period [s]",
             "mpm_max": "most probable max"}
    parts.append("<h2>Summary</h2>\n<p>Over the output samples of the run; the times are those of the "
                 "first sample at the extreme.</p>\n" +
                 table(["column", "unit", "min", "time of min [s]", "max", "time of max [s]", "mean"] +
                       [names[k] for k in extra], rows))

    if run.static:
        cols = [c for c in run.columns if c in run.static]
        rest = sorted((k for k in run.static if k not in cols), key=natural)
        parts.append("<h2>Static results</h2>\n<p>At the equilibrium of the last static stage (static.json).</p>\n")
        if cols:
            parts.append(table(["column", "unit", "value"], [[fmt(c), fmt(run.unit(c)), fmt(run.static[c])]
                                                             for c in cols]))
        if rest:
            parts.append(f"<details><summary>all {len(run.static)} columns</summary>\n" +
                         table(["column", "unit", "value"],
                               [[fmt(c), fmt(run.unit(c)), fmt(run.static[c])] for c in rest]) + "</details>\n")

    stages = s.get("stages", [])
    if stages:
        keys = []
        for st in stages:
            keys += [k for k in st if k not in keys and k not in ("solver", "type")]
        parts.append("<h2>Solver statistics</h2>\n" +
                     table(["", *[f"stage {i + 1}: {st.get('type', '')}" for i, st in enumerate(stages)]],
                           [[fmt(k), *[fmt(st.get(k)) for st in stages]] for k in keys]))

    parts.append("<h2>Plots</h2>\n")
    for r in recs:
        with open(os.path.join(plot_dir, r["file"]), "rb") as f:
            data = base64.b64encode(f.read()).decode("ascii")
        parts.append(f"<figure><img alt='{fmt(r['channel'])}' src='data:image/png;base64,{data}'></figure>\n")
    parts.append("</body></html>\n")
    path = os.path.join(run_dir, "report.html")
    with open(path, "w") as f:
        f.write("".join(parts))
    print(f"offdyn: wrote {path} ({len(recs)} plots)", file=sys.stderr)


# ---------------------------------------------------------------- RAO check

def cmd_rao(csv_path, png):
    """rao_check.csv (period, omega, heading_deg, DOF_amplitude, DOF_phase_lead_deg...) -> one PNG:
    amplitude and phase lead against period, a row per DOF, a curve per heading."""
    if not os.path.isfile(csv_path):
        raise Bad(f"'{csv_path}' does not exist")
    plt = need_matplotlib()
    header, cols = read_csv(csv_path)
    dofs = [h[:-len("_amplitude")] for h in header if h.endswith("_amplitude")]
    heads = sorted(set(cols["heading_deg"]))
    fig, axes = plt.subplots(len(dofs), 2, figsize=(10, 2.5 * len(dofs) + 0.5), dpi=72, squeeze=False)
    for i, d in enumerate(dofs):
        amp = "amplitude [deg/m]" if d in ("roll", "pitch", "yaw") else "amplitude [m/m]"
        for j, (suffix, what) in enumerate((("_amplitude", amp), ("_phase_lead_deg", "phase lead [deg]"))):
            ax = axes[i][j]
            for h in heads:
                idx = [k for k, v in enumerate(cols["heading_deg"]) if v == h]
                ax.plot([cols["period"][k] for k in idx], [cols[d + suffix][k] for k in idx], label=f"{h:g} deg")
            ax.set_title(f"{d} {what}", fontsize=10)
            ax.grid(True, alpha=0.3)
            if i == len(dofs) - 1:
                ax.set_xlabel("period [s]")
    axes[0][0].legend(fontsize=8, title="heading")
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    print(f"offdyn: wrote {png}", file=sys.stderr)


# ---------------------------------------------------------------- operability chart

def read_table(path):
    """Header and rows of strings (quoted cells as offdyn writes them)."""
    import csv
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise Bad(f"'{path}' is empty")
    return rows[0], rows[1:]


def cmd_limits(csv_path, png, value, axes):
    """limits.csv of `offdyn limits` -> the operability chart: a panel per
    named case (with and without a shock absorber), in each the first grid
    axis down and the second across (Tp x heading), each cell coloured and
    labelled by the limiting value; a third axis and more are reduced to
    their minimum (the most limiting). Grey where the range's lower end
    already exceeds the limit ('<LO'); '>=HI' where the upper end passes."""
    if not os.path.isfile(csv_path):
        raise Bad(f"'{csv_path}' does not exist")
    head, rows = read_table(csv_path)
    if value not in head:
        raise Bad(f"'{csv_path}' has no column '{value}'")
    axes = [a for a in axes if a]
    for a in axes:
        if a not in head:
            raise Bad(f"'{csv_path}' has no column '{a}'")
    plt = need_matplotlib()
    import numpy as np
    iv, ist = head.index(value), head.index("status")
    exc = value[:-len("_limit")] + "_exceeds" if value.endswith("_limit") else ""
    iex = head.index(exc) if exc in head else None
    icase = head.index("case_name") if "case_name" in head else None

    def num(s):
        try:
            return float(s)
        except ValueError:
            return s

    def order(vals):
        return sorted(vals, key=lambda x: (isinstance(x, str), x))

    def label(x):
        return f"{x:g}" if isinstance(x, float) else str(x)

    panels = {}  # case -> {(y, x): (value, status, exceeds)}
    for r in rows:
        v = float(r[iv]) if r[iv] else float("nan")
        st = r[ist]
        k = tuple(num(r[head.index(a)]) for a in axes[:2])
        cells = panels.setdefault(r[icase] if icase is not None else "", {})
        old = cells.get(k)
        worse = st == "below_range" or (not math.isnan(v) and (math.isnan(old[0]) or v < old[0])) if old else True
        if old is None or (old[1] != "below_range" and worse):
            cells[k] = (v, st, r[iex] if iex is not None else "")
    keys = [k for cells in panels.values() for k in cells]
    ys = order({k[0] for k in keys}) if axes else [""]
    xs = order({k[1] for k in keys}) if len(axes) > 1 else [""]
    vals = [c[0] for cells in panels.values() for c in cells.values() if not math.isnan(c[0])]
    lo, hi = (min(vals), max(vals)) if vals else (0, 1)
    fig, axs = plt.subplots(1, len(panels), figsize=(len(panels) * (1.1 * len(xs) + 2.5) + 1, 0.6 * len(ys) + 2),
                            dpi=80, squeeze=False)
    for ax, (case, cells) in zip(axs[0], panels.items()):
        grid = np.full((len(ys), len(xs)), np.nan)
        for k, (v, st, ex) in cells.items():
            grid[ys.index(k[0]) if axes else 0, xs.index(k[1]) if len(axes) > 1 else 0] = v
        im = ax.imshow(grid, cmap="RdYlGn", origin="lower", aspect="auto", vmin=lo, vmax=hi)
        for k, (v, st, ex) in cells.items():
            i, j = (ys.index(k[0]) if axes else 0), (xs.index(k[1]) if len(axes) > 1 else 0)
            if st in ("below_range", "failed"):
                ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, color="0.75" if st == "below_range" else "0.55"))
                text = (f"<{num(ex):g}" if ex else "none") if st == "below_range" else "failed"
            else:
                text = (">=" if st == "above_range" else "") + f"{v:.3g}"
            ax.text(j, i, text, ha="center", va="center", fontsize=8)
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([label(x) for x in xs])
        ax.set_yticks(range(len(ys)))
        ax.set_yticklabels([label(y) for y in ys])
        ax.set_xlabel(axes[1] if len(axes) > 1 else "")
        ax.set_ylabel(axes[0] if axes else "")
        ax.set_title((case + ": " if case else "") + value +
                     (" (minimum over " + ", ".join(axes[2:]) + ")" if len(axes) > 2 else ""), fontsize=10)
    fig.colorbar(im, ax=list(axs[0]), label=value)
    fig.savefig(png, bbox_inches="tight")
    plt.close(fig)
    print(f"offdyn: wrote {png}", file=sys.stderr)


def main(argv):
    ap = argparse.ArgumentParser(prog="offdyn_post.py", description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("plot")
    p.add_argument("run_dir")
    p.add_argument("--channels", default="")
    p.add_argument("--out", default=None)
    p.add_argument("--ranges", action="store_true")
    r = sub.add_parser("report")
    r.add_argument("run_dir")
    q = sub.add_parser("rao")
    q.add_argument("csv")
    q.add_argument("png")
    lim = sub.add_parser("limits")
    lim.add_argument("csv")
    lim.add_argument("png")
    lim.add_argument("--value", required=True)
    lim.add_argument("--axes", default="")
    a = ap.parse_args(argv)
    try:
        if a.cmd == "plot":
            cmd_plot(a.run_dir, [c for c in a.channels.split(",") if c], a.out, a.ranges)
        elif a.cmd == "report":
            cmd_report(a.run_dir)
        elif a.cmd == "limits":
            cmd_limits(a.csv, a.png, a.value, a.axes.split(","))
        else:
            cmd_rao(a.csv, a.png)
    except Bad as e:
        print(f"offdyn: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
