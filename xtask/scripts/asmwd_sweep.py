#!/usr/bin/env python3
"""The ASMWD defaults sweep (issue 20): one option changed at a time from the current
defaults, each configuration evaluated with `cargo xtask eval` on every collection, ranked by
mean geodesic error within each collection; the criterion is the mean of those ranks.

    python3 xtask/scripts/asmwd_sweep.py --out results-sweep [--pairs 10] \
        [--datasets synthetic:4,../shared/datasets/FAUST_r:30,...] [--xtask PATH]

Each dataset is PATH:EVERY: its pairs are every EVERY-th of its list (a spread over subjects,
poses and classes instead of the head of the list).

Writes OUT/sweep.md (the table) and OUT/sweep.json. Collections that are absent are skipped
(and said so). Only the standard library is used.
"""
import argparse
import json
import os
import subprocess
import sys

# (name, extra `xtask eval` arguments); the first is the current default.
CONFIGS = [
    ("default (e_low 100, α 10, L 8, J 5, rings 2, intrinsic δ, area-RMS, K 200)", []),
    ("e_low 20", ["--e-low", "20"]),
    ("e_low 50", ["--e-low", "50"]),
    ("e_low 200", ["--e-low", "200"]),
    ("α 3", ["--alpha", "3"]),
    ("α 30", ["--alpha", "30"]),
    ("α 3,30 (96-D)", ["--alpha", "3,30"]),
    ("L 6, J 7", ["--angles", "6", "--scales", "7"]),
    ("L 12, J 3", ["--angles", "12", "--scales", "3"]),
    ("K 100", ["--k", "100"]),
    ("K 300", ["--k", "300"]),
    ("rings 0", ["--smoothing-rings", "0"]),
    ("rings 4", ["--smoothing-rings", "4"]),
    ("area-weighted δ", ["--area-weighted-delta"]),
    ("L2 columns", ["--columns", "l2"]),
]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", required=True)
    p.add_argument("--pairs", type=int, default=10)
    p.add_argument(
        "--datasets",
        default="synthetic:4,../shared/datasets/FAUST_r:30,../shared/datasets/TOSCA_r_iso:28,"
        "../shared/datasets/TOSCA_r_noniso:9",
    )
    p.add_argument("--xtask", default=None, help="xtask binary (default: cargo xtask)")
    p.add_argument("--cache", default=None, help="descriptor cache (default OUT/cache)")
    p.add_argument("--only", default=None, help="comma-separated config indices to run")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    cache = a.cache or os.path.join(a.out, "cache")
    base = [a.xtask] if a.xtask else ["cargo", "xtask"]
    datasets = []
    for item in a.datasets.split(","):
        d, _, every = item.partition(":")
        if d != "synthetic" and not os.path.isdir(d):
            print(f"skipped {d}: not found", file=sys.stderr)
            continue
        datasets.append((d, every or "1"))
    chosen = range(len(CONFIGS)) if a.only is None else [int(i) for i in a.only.split(",")]
    errors = {}  # (config index, dataset) -> mean geodesic error
    for ci in chosen:
        name, extra = CONFIGS[ci]
        for d, every in datasets:
            tag = os.path.basename(d.rstrip("/"))
            out = os.path.join(a.out, f"c{ci:02d}_{tag}")
            res = os.path.join(out, "results.json")
            if not os.path.exists(res):
                cmd = base + ["eval", "--dataset", d, "--pairs", str(a.pairs), "--every", every, "--descriptors", "asmwd",
                              "--cache", cache, "--out", out] + extra
                print(f"[{ci}] {name} on {tag}: {' '.join(cmd)}", file=sys.stderr, flush=True)
                with open(out + ".log", "w") as log:
                    r = subprocess.run(cmd, stderr=log, stdout=log)
                if r.returncode != 0:
                    sys.exit(f"failed: {' '.join(cmd)} (see {out}.log)")
            with open(res) as f:
                r = json.load(f)
            e = r["descriptors"]["ASMWD"]
            errors[(ci, tag)] = (e["mean_geodesic_error"], e["seconds_per_shape"])
    tags = [os.path.basename(d.rstrip("/")) for d, _ in datasets]
    ranks = {}
    for t in tags:
        order = sorted(chosen, key=lambda ci: errors[(ci, t)][0])
        for r, ci in enumerate(order):
            ranks[(ci, t)] = r + 1
    mean_rank = {ci: sum(ranks[(ci, t)] for t in tags) / len(tags) for ci in chosen}
    lines = [
        f"| configuration | " + " | ".join(tags) + " | mean rank | s/shape |",
        "|---|" + "---|" * len(tags) + "---|---|",
    ]
    for ci in sorted(chosen, key=lambda c: (mean_rank[c], c)):
        cells = [f"{errors[(ci, t)][0]:.3f} ({ranks[(ci, t)]})" for t in tags]
        secs = sum(errors[(ci, t)][1] for t in tags) / len(tags)
        lines.append(f"| {CONFIGS[ci][0]} | " + " | ".join(cells) + f" | {mean_rank[ci]:.2f} | {secs:.1f} |")
    table = "\n".join(lines) + "\n"
    spread = ", ".join(f"{os.path.basename(d.rstrip('/'))} every {e}th" for d, e in datasets)
    header = (f"ASMWD sweep: mean geodesic error (rank within the collection), {a.pairs} pairs of "
              f"each collection ({spread}), both directions, nearest neighbours.\n\n")
    with open(os.path.join(a.out, "sweep.md"), "w") as f:
        f.write(header + table)
    with open(os.path.join(a.out, "sweep.json"), "w") as f:
        json.dump({"pairs": a.pairs, "datasets": tags,
                   "configs": [{"name": CONFIGS[ci][0], "args": CONFIGS[ci][1], "mean_rank": mean_rank[ci],
                                "errors": {t: errors[(ci, t)][0] for t in tags}} for ci in chosen]},
                  f, indent=1)
    print(header + table)


if __name__ == "__main__":
    main()
