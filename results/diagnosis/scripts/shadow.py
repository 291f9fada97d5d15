"""The expert drives; a trained policy watches the same observations and its would-be action is logged.
Per frame: expert action, policy action (mm / mrad), phase proxy (contact, progress)."""
import sys, json
import numpy as np
from pathlib import Path
from tfs_cli.bench.expert import ExpertPolicy
from tfs_cli.bench.rollout import run_trials, CameraPool
from tfs_cli.config import load_preset
from tfs_cli.methods.load import load_policy
from tfs_cli.sim.tasks.spec import load_task_spec

run, setting, n = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3])
student = load_policy(run)
cfg = load_preset("cpu")

class Shadow:
    privileged = True
    def __init__(self):
        self.expert = ExpertPolicy(30); self.log = []
        self.needs_rgb = bool(getattr(student, "needs_rgb", True))
    def reset(self, seeds, tasks):
        self.expert.reset(seeds, tasks); self.tasks = tasks
        student.reset(seeds, tasks) if getattr(student, "privileged", False) else student.reset(seeds)
        self.done = self.expert.done
    def act(self, obs):
        a = self.expert.act(obs); self.done = self.expert.done
        b = student.act(obs)
        self.log.append((a.copy(), b.copy(), [t.score for t in self.tasks]))
        return a

shadow = Shadow()
spec = load_task_spec(setting)
cams = CameraPool(cfg["sim"]["camera"]["width"], cfg["sim"]["camera"]["height"]) if shadow.needs_rgb else None
out = []
run_trials(shadow, spec, cfg["sim"], [(k, 300000 + k) for k in range(n)], out.append, cams, timeline_hz=5)
A = np.array([l[0] for l in shadow.log]); B = np.array([l[1] for l in shadow.log]); P = np.array([l[2] for l in shadow.log])
print("expert successes", sum(o.success for o in out), "frames", len(A))
for row in range(n):
    frames = min(o.frames for o in out if o.trial == row)
    a, b = A[:frames, row] * 1000, B[:frames, row] * 1000
    err = np.abs(a - b)[:, :6]
    print(f"row {row}: frames {frames}; mean |a| {np.abs(a[:, :6]).mean(0).round(2)}; mean |err| {err.mean(0).round(2)}")
    for lo, hi in ((0, 90), (90, 180), (180, 270), (270, frames)):
        if lo < frames:
            seg = slice(lo, min(hi, frames))
            corr = [np.corrcoef(a[seg, c], b[seg, c])[0, 1] if a[seg, c].std() > 1e-6 else np.nan for c in range(3)]
            print(f"   frames {lo}-{min(hi, frames)}: |a| {np.abs(a[seg, :3]).mean(0).round(2)} |err| {err[seg, :3].mean(0).round(2)} corr {np.round(corr, 2)}")
