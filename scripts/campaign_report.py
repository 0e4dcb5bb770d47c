#!/usr/bin/env python3
"""Render a bioquad_campaign rows file (docs/campaign.md) as figures and a Markdown table.

Usage:
    python3 scripts/campaign_report.py runs.csv [--out DIR] [--metric KEY] [--param KEY ...]
                                       [--markdown FILE] [--prefix TEXT]

Per controller: the pass rate (bar chart), the distribution of the metric (default: the RMS position
error after the transient) as a box plot and as a CDF, and the metric against each sampled parameter
given with --param (scatter). Writes pass_rate.png, <metric>_box.png, <metric>_cdf.png and
<metric>_vs_<param>.png into DIR (default: figures) and prints each path; --markdown writes the summary
table (flights, pass rate, faults, invalid flights, median / 95th percentile / max of the metric) to
FILE ('-': standard output). The metric's axes are logarithmic when every value of it is positive, else
linear (a metric that is zero or null everywhere). --metric is a summary metric column; --param a sampled
one, a vector by its first element (vehicle.inertia_kgm2) or by the element named (vehicle.inertia_kgm2[2]).
Shares the CSV metadata reader and the figure style of scripts/plot.py. Bad input (a cut last row
included: --resume finishes the campaign first) prints a one-line error on stderr and exits with status 2,
before any figure is written.
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import plot  # noqa: E402  (scripts/plot.py: metadata reader, figure style, InputError)

plt = plot.plt
np = plot.np


def load_rows(path):
    """(metadata, header, rows as lists of strings) of a rows file; the reason field may hold commas."""
    with open(path, encoding="utf-8", errors="replace") as f:
        meta, header = plot.read_header(f)
        if "fingerprint" not in meta:
            raise plot.InputError("not a bioquad_campaign rows file (no fingerprint metadata)")
        n = len(header)
        rows = []
        for line in f:
            if not line.endswith("\n"):  # a campaign killed while writing it
                raise plot.InputError(f"its last row is cut short: bioquad_campaign --resume finishes it ({line[:40]}...)")
            line = line.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            head, sep, reason = line.partition(',"')  # the quoted reason is the last field
            fields = head.split(",")
            if len(fields) != n - 1 or not sep:
                raise plot.InputError(f"bad row: {line[:60]}")
            rows.append(fields + [reason[:-1].replace('""', '"')])
    if not rows:
        raise plot.InputError("no rows")
    return meta, header, rows


def column(header, rows, name, rows_of=None):
    i = header.index(name)
    try:
        return np.array([float(r[i]) if r[i] not in ("", "nan") else np.nan for r in (rows_of or rows)])
    except ValueError:
        raise plot.InputError(f"{name}: not a numeric column") from None


def scale(values):
    """'log' when every finite value is positive (and there is one), else 'linear': a log axis cannot show
    a zero (a metric such as time_at_rotor_limits_s), and one without data cannot be drawn at all."""
    v = np.concatenate([np.asarray(x, dtype=float) for x in values]) if len(values) else np.array([])
    v = v[np.isfinite(v)]
    return "log" if len(v) and (v > 0).all() else "linear"


def sampled_columns(header):
    """The sampled elements: the columns between controller and noise_seed."""
    return header[2:header.index("noise_seed")]


def per_controller(meta, header, rows):
    order = meta.get("controllers", "").split() or sorted({r[1] for r in rows})
    return [(c, [r for r in rows if r[1] == c]) for c in order if any(r[1] == c for r in rows)]


def summary_table(meta, header, rows, metric):
    lines = [f"| controller | rows | pass rate | faults | invalid | {metric} median | 95th percentile | max |",
             "|---|---|---|---|---|---|---|---|"]
    st, ps = header.index("status"), header.index("pass")
    for name, rs in per_controller(meta, header, rows):
        values = column(header, rs, metric)
        values = values[np.isfinite(values)]
        q = (lambda p: f"{np.percentile(values, p):.4g}") if len(values) else (lambda p: "-")
        passed = sum(r[ps] == "true" for r in rs)
        lines.append(f"| `{name}` | {len(rs)} | {100 * passed / len(rs):.1f} % | {sum(r[st] == 'fault' for r in rs)} | "
                     f"{sum(r[st] == 'invalid' for r in rs)} | {q(50)} | {q(95)} | "
                     f"{f'{values.max():.4g}' if len(values) else '-'} |")
    return "\n".join(lines)


def save(fig, out, name):
    path = out / name
    fig.tight_layout()
    fig.savefig(path, dpi=plot.DPI)
    plt.close(fig)
    print(path)


def figures(meta, header, rows, metric, params, out, prefix):
    groups = per_controller(meta, header, rows)
    names = [g[0] for g in groups]
    ps = header.index("pass")
    fig, ax = plt.subplots(figsize=(max(6, 0.8 * len(names)), 4))
    rates = [100 * sum(r[ps] == "true" for r in rs) / len(rs) for _, rs in groups]
    ax.bar(names, rates, color=[f"C{i}" for i in range(len(names))])
    ax.set_ylabel("pass rate [%]")
    ax.set_ylim(0, 100)
    ax.set_title(f"{meta.get('campaign', '')}: flights passing the criteria")
    ax.tick_params(axis="x", rotation=45)
    ax.grid(True, axis="y")
    save(fig, out, f"{prefix}pass_rate.png")

    data = [column(header, rs, metric) for _, rs in groups]
    data = [d[np.isfinite(d)] for d in data]
    fig, ax = plt.subplots(figsize=(max(6, 0.8 * len(names)), 4))
    ax.boxplot([d if len(d) else [np.nan] for d in data], tick_labels=names, showfliers=True)
    ax.set_yscale(scale(data))
    ax.set_ylabel(metric)
    ax.set_title(f"{metric} per controller (flights that ran)")
    ax.tick_params(axis="x", rotation=45)
    ax.grid(True, axis="y")
    save(fig, out, f"{prefix}{metric}_box.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    for i, (name, d) in enumerate(zip(names, data)):
        if len(d):
            x = np.sort(d)
            ax.step(x, np.arange(1, len(x) + 1) / len(x), where="post", color=f"C{i}", label=name)
    ax.set_xscale(scale(data))
    ax.set_xlabel(metric)
    ax.set_ylabel("fraction of flights")
    ax.set_title(f"CDF of {metric}")
    if any(len(d) for d in data):
        ax.legend(fontsize=8)
    ax.grid(True)
    save(fig, out, f"{prefix}{metric}_cdf.png")

    for p in params:
        cols = [h for h in sampled_columns(header) if h == p or h.startswith(p + "[")]
        fig, ax = plt.subplots(figsize=(7, 4))
        for i, (name, rs) in enumerate(groups):
            ax.scatter(column(header, rs, cols[0]), column(header, rs, metric), s=4, color=f"C{i}", label=name)
        ax.set_yscale(scale(data))
        ax.set_xlabel(cols[0])
        ax.set_ylabel(metric)
        ax.set_title(f"{metric} against {cols[0]}")
        ax.legend(fontsize=8, markerscale=3)
        ax.grid(True)
        save(fig, out, f"{prefix}{metric}_vs_{p.replace('.', '_')}.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("rows", type=Path)
    ap.add_argument("--out", type=Path, default=Path("figures"))
    ap.add_argument("--metric", default="rms_position_error_after_transient_m")
    ap.add_argument("--param", action="append", default=[])
    ap.add_argument("--markdown")
    ap.add_argument("--prefix", default="")
    a = ap.parse_args()
    try:
        meta, header, rows = load_rows(a.rows)
        metrics = header[header.index("samples") + 1:header.index("reason")]
        if a.metric not in metrics:
            raise plot.InputError(f"--metric {a.metric}: not a summary metric of the rows file ({', '.join(metrics[:4])}, ...)")
        for p in a.param:  # checked before any figure is written
            if not any(h == p or h.startswith(p + "[") for h in sampled_columns(header)):
                raise plot.InputError(f"--param {p}: not a sampled column (the sampled ones: "
                                      f"{', '.join(sampled_columns(header)) or 'none'})")
        a.out.mkdir(parents=True, exist_ok=True)
        figures(meta, header, rows, a.metric, a.param, a.out, a.prefix)
        table = summary_table(meta, header, rows, a.metric)
    except (OSError, plot.InputError) as e:
        print(f"campaign_report.py: error: {a.rows}: {e}", file=sys.stderr)
        return 2
    if a.markdown == "-":
        print(table)
    elif a.markdown:
        Path(a.markdown).write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
