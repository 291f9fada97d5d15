"""Summaries of experiment records: per cell, score, success, classes, and for failures where they stopped."""
import json, sys, glob, collections
import numpy as np
for path in sorted(glob.glob("/work/runs/exp/results/**/trials.jsonl", recursive=True)):
    recs = [json.loads(l) for l in open(path) if l.strip()]
    if not recs: continue
    by = collections.defaultdict(list)
    for r in recs: by[(r["method"], r["setting"])].append(r)
    for (m, s), rs in by.items():
        classes = collections.Counter(r.get("failure_class") for r in rs)
        fails = [r for r in rs if not r["success"]]
        def last_rise(r):
            p = r["timeline"]["progress"]; hz = r["timeline"]["hz"]
            idx = [i for i in range(1, len(p)) if p[i] > p[i-1] + 1e-9]
            return (idx[-1] / hz) if idx else None
        first_contact = [ (r["timeline"]["contact"].index(1) / r["timeline"]["hz"]) if 1 in r["timeline"]["contact"] else None for r in fails]
        print(f"{path.split('results/')[1]:45s} {m:12s} {s:10s} n={len(rs)} score={np.mean([r['score'] for r in rs]):.3f} "
              f"succ={sum(r['success'] for r in rs)} {dict(classes)}")
        if fails:
            print("   failed: final progress", [round(r["score"], 2) for r in fails])
            print("   last progress rise (s)", [last_rise(r) for r in fails])
            print("   first contact (s)", first_contact)
            print("   mean speed last 5 s (mm/s)", [int(np.mean(r["timeline"]["speed_mm_s"][-25:])) for r in fails])
