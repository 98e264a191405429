#!/usr/bin/python3
"""Markdown table of one or more sweeps' sweep_means.csv (and one-part counts from sweep.csv).
    experiments/sweeps/summarize.py SWEEP_OUTPUT_DIR [...] > table.md"""
import collections
import csv
import os
import sys

print("| sweep | setting | parameters | ok | CD | Hamming | GCE | LCE | 1 − RI | parts | human parts | one-part | s / model |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for d in sys.argv[1:]:
    one = collections.Counter()
    with open(os.path.join(d, "sweep.csv")) as f:
        for r in csv.DictReader(f):
            if r["status"] == "ok" and r["parts"] == "1":
                one[r["setting"]] += 1
    with open(os.path.join(d, "sweep_means.csv")) as f:
        for r in csv.DictReader(f):
            keys = [k for k in r if "." in k and r[k]]
            cell = lambda k, n=3: f"{float(r[k]):.{n}f}" if r[k] else "–"
            print(f"| {os.path.basename(d.rstrip('/'))} | {r['setting']} | " + ", ".join(f"`{k}={r[k]}`" for k in keys) +
                  f" | {r['ok']}/{r['runs']} | {cell('mean_cd')} | {cell('mean_hd')} | {cell('mean_gce_area')} | "
                  f"{cell('mean_lce_area')} | {cell('mean_one_minus_ri')} | {cell('mean_parts', 1)} | {cell('mean_human_parts', 1)} | "
                  f"{one[r['setting']]} | {cell('mean_seconds', 2)} |")
