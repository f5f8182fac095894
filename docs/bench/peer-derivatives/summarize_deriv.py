#!/usr/bin/env python3
"""Summarise peers-derivatives.jsonl (all raw lines of run_bench_deriv.sh).

    python3 summarize_deriv.py [peers-derivatives.jsonl]

For each (peer, robot, algo): median over runs of the per-run ns_median
(itself the median over batches), with [min..max] of the per-run medians;
plus the check lines' errors (max over runs).
"""
import json
import statistics
import sys

path = sys.argv[1] if len(sys.argv) > 1 else "results-deriv/peers-derivatives.jsonl"
rows, checks, order_r, order_a = {}, {}, [], []
for line in open(path):
    d = json.loads(line)
    r = d["robot"]
    if r not in order_r:
        order_r.append(r)
    if "algo" not in d:
        checks.setdefault((d["peer"], r), []).append(d)
        continue
    if d["algo"] not in order_a:
        order_a.append(d["algo"])
    rows.setdefault((d["peer"], r, d["algo"]), []).append(d["ns_median"])

PEERS = ["pinocchio-cpp", "casadi-codegen"]
print("| robot | algo | " + " | ".join(f"{p} ns (median of runs) [min..max]" for p in PEERS)
      + " | ratio pin/casadi |")
print("|---|---|" + "---|" * len(PEERS) + "---|")
for r in order_r:
    for a in order_a:
        cells, med = [], {}
        for p in PEERS:
            xs = rows.get((p, r, a))
            if not xs:
                cells.append("-")
                continue
            med[p] = statistics.median(xs)
            cells.append(f"{med[p]:.0f} [{min(xs):.0f}..{max(xs):.0f}] (n={len(xs)})")
        ratio = (f"{med['pinocchio-cpp'] / med['casadi-codegen']:.2f}"
                 if len(med) == 2 else "-")
        print(f"| {r} | {a} | " + " | ".join(cells) + f" | {ratio} |")
print()
for (p, r), ds in checks.items():
    keys = [k for k in ds[0] if k.startswith("max_rel_err") and k != "max_rel_err_by_algo"]
    s = ", ".join(f"{k}={max(d[k] for d in ds):.2e}" for k in keys)
    extra = ""
    if "max_rel_err_by_algo" in ds[0]:
        by = {k: max(d["max_rel_err_by_algo"][k] for d in ds) for k in ds[0]["max_rel_err_by_algo"]}
        extra = "; by algo: " + ", ".join(f"{k}={v:.2e}" for k, v in by.items())
    frame = ds[0].get("end_frame", "?")
    print(f"check {p} {r}: {ds[0]['check']} x{len(ds)} (all: "
          f"{'ok' if all(d['check'] == 'ok' for d in ds) else 'FAIL'}), end_frame={frame}, {s}{extra}")
