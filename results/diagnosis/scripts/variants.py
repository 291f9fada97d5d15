"""Run-time variants of one trained policy on experiment seeds: executed horizon n and zero sampling noise.
    python variants.py RUN SETTING TRIALS OUT.json"""
import sys, json, time
import numpy as np
import torch
from pathlib import Path
from tfs_cli.bench.rollout import run_trials, CameraPool
from tfs_cli.bench.timeline import failure_class
from tfs_cli.config import load_preset
from tfs_cli.methods.load import load_policy
from tfs_cli.sim.tasks.spec import load_task_spec
from tfs_cli.trials import make_record

torch.set_num_threads(1)
run, setting, n, out_path = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3]), Path(sys.argv[4])
executes = [int(x) for x in (sys.argv[5] if len(sys.argv) > 5 else "8,4,2").split(",")]
cfg = load_preset("cpu"); spec = load_task_spec(setting)
results = json.loads(out_path.read_text()) if out_path.exists() else {}
for execute in executes:
    for noise in ("sampled", "zero"):
        name = f"execute {execute}, {noise} noise"
        if name in results:
            continue
        policy = load_policy(run)
        policy.execute = execute
        if noise == "zero":
            policy.noise = lambda p=policy: torch.zeros(len(p.generators), p.spec.actions, 7)
        cams = CameraPool(cfg["sim"]["camera"]["width"], cfg["sim"]["camera"]["height"]) if policy.needs_rgb else None
        found = []
        t = time.time()
        for first in range(0, n, 10):
            run_trials(policy, spec, cfg["sim"], [(k, 300000 + k) for k in range(first, min(first + 10, n))], found.append,
                       cams, timeline_hz=5)
        records = [make_record("x", setting, spec["type"], o, None, 30) for o in found]
        classes = {}
        for r in records:
            c = failure_class(r, 5.0, spec.get("perturbation") is not None)
            classes[c] = classes.get(c, 0) + 1
        results[name] = {"score": float(np.mean([r["score"] for r in records])), "success": sum(r["success"] for r in records),
                         "classes": classes, "seconds": round(time.time() - t, 1)}
        print(name, results[name], flush=True)
        out_path.write_text(json.dumps(results, indent=1))
