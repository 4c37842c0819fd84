#!/usr/bin/env python3
"""Turns modulation_bench JSON into a markdown table (stdout) and a log-log
SVG plot of cost against the number of obstacles K. Standard library only."""
import json
import math
import sys


def medians(path):
    data = json.load(open(path))
    out = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median":
            continue
        name = b["run_name"] if "run_name" in b else b["name"]
        out[name] = b["cpu_time"]  # ns (time_unit ns by default)
    return out, data.get("context", {})


def table(m):
    rows = ["| scene | closed form (ns) | literal E D E^-1 (ns) | literal / closed | culled, sigma = 1e-3 (ns) | closed / culled |",
            "|---|---:|---:|---:|---:|---:|"]
    for K in (1, 10, 100, 1000):
        c = m.get(f"BM_ClosedForm3D/{K}")
        l = m.get(f"BM_Literal3D/{K}")
        u = m.get(f"BM_ClosedFormCulled3D/{K}")
        if c is None:
            continue
        rows.append(f"| 3-D, K = {K} | {c:.0f} | {l:.0f} | {l / c:.1f}x | {u:.0f} | {c / u:.1f}x |")
    c = m.get("BM_ClosedForm7D/2")
    l = m.get("BM_Literal7D/2")
    if c is not None:
        rows.append(f"| 7-D, K = 2 | {c:.0f} | {l:.0f} | {l / c:.1f}x | - | - |")
    return "\n".join(rows)


def svg(m, path):
    series = {}
    for name, t in m.items():
        if name.startswith("Scaling/"):
            label, K = name[len("Scaling/"):].rsplit("/", 1)
            series.setdefault(label, []).append((int(K), t))
    W, H, L, B, R, T = 640, 420, 70, 50, 20, 20
    ks = [k for s in series.values() for k, _ in s]
    ts = [t for s in series.values() for _, t in s]
    if not ks:
        return
    x0, x1 = math.log10(min(ks)), math.log10(max(ks))
    y0, y1 = math.floor(math.log10(min(ts))), math.ceil(math.log10(max(ts)))
    X = lambda k: L + (math.log10(k) - x0) / (x1 - x0) * (W - L - R)
    Y = lambda t: H - B - (math.log10(t) - y0) / (y1 - y0) * (H - B - T)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<line x1="{L}" y1="{H-B}" x2="{W-R}" y2="{H-B}" stroke="black"/>',
           f'<line x1="{L}" y1="{T}" x2="{L}" y2="{H-B}" stroke="black"/>']
    k = 1
    while k <= max(ks):
        out.append(f'<line x1="{X(k):.1f}" y1="{H-B}" x2="{X(k):.1f}" y2="{H-B+5}" stroke="black"/>'
                   f'<text x="{X(k):.1f}" y="{H-B+18}" text-anchor="middle">{k}</text>')
        k *= 4
    for e in range(y0, y1 + 1):
        label = {0: "1 ns", 3: "1 us", 6: "1 ms"}.get(e, f"1e{e} ns")
        out.append(f'<line x1="{L-5}" y1="{Y(10**e):.1f}" x2="{W-R}" y2="{Y(10**e):.1f}" stroke="#ddd"/>'
                   f'<text x="{L-8}" y="{Y(10**e)+4:.1f}" text-anchor="end">{label}</text>')
    colours = ["#1f77b4", "#d62728", "#2ca02c"]
    for i, (label, pts) in enumerate(sorted(series.items())):
        pts.sort()
        d = " ".join(f"{X(k):.1f},{Y(t):.1f}" for k, t in pts)
        out.append(f'<polyline points="{d}" fill="none" stroke="{colours[i % 3]}" stroke-width="2"/>')
        out.append(f'<text x="{L+10}" y="{T+16+16*i}" fill="{colours[i % 3]}">{label}</text>')
    # Reference slopes K and K^2 through the first closed-form point.
    base = sorted(series.get("ClosedForm3D", []))
    if base:
        k0, t0 = base[0]
        for p, dash in ((1, "4,4"), (2, "2,6")):
            k1 = max(ks)
            out.append(f'<line x1="{X(k0):.1f}" y1="{Y(t0):.1f}" x2="{X(k1):.1f}" y2="{Y(t0*(k1/k0)**p):.1f}" stroke="gray" stroke-dasharray="{dash}"/>'
                       f'<text x="{X(k1)-4:.1f}" y="{max(Y(t0*(k1/k0)**p), T)+14:.1f}" text-anchor="end" fill="gray">~K^{p}</text>')
    out.append(f'<text x="{(L+W-R)/2}" y="{H-12}" text-anchor="middle">number of obstacles K (3-D rotated ellipsoids)</text>')
    out.append(f'<text x="16" y="{(T+H-B)/2}" transform="rotate(-90 16 {(T+H-B)/2})" text-anchor="middle">CPU time per evaluation</text>')
    out.append("</svg>")
    open(path, "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    m, context = medians(sys.argv[1])
    print(table(m))
    svg(m, sys.argv[2])
