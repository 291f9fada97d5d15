"""Paired difference of two cells' records on the same seeds: mean difference, bootstrap 95% interval, sign-flip p."""
import json, sys
import numpy as np
from tfs_cli.report.stats import bootstrap, sign_flip_p
a, b = ({json.loads(l)["seed"]: json.loads(l) for l in open(p) if l.strip()} for p in sys.argv[1:3])
seeds = sorted(set(a) & set(b))
for metric in ("score", "success"):
    d = np.array([float(a[s][metric]) - float(b[s][metric]) for s in seeds])
    lo, hi = bootstrap(d)
    print(f"{metric}: A {np.mean([float(a[s][metric]) for s in seeds]):.3f}  B {np.mean([float(b[s][metric]) for s in seeds]):.3f}"
          f"  A−B {d.mean():+.3f} [{lo:+.3f}, {hi:+.3f}]  sign-flip p = {sign_flip_p(d):.4f}  (n = {len(seeds)})")
