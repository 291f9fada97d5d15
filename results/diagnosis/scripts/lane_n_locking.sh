#!/bin/bash
# lane N (repo2, work3 store): camera DP+T+F on locking at 10k steps, snapshots at 3000 and 6000 of the same run, each benched
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
RUN=runs_steps10k/policy/dp_tf/locking
snap() {
  while true; do
    s=$(/work/main/.venv/bin/python -c "import json,sys; print(max([json.loads(l)['step'] for l in open('$RUN/metrics.jsonl') if 'val_loss' in l] or [0]))" 2>/dev/null)
    if [ "${s:-0}" -ge $1 ]; then mkdir -p runs_snap$1/policy/dp_tf; rm -rf runs_snap$1/policy/dp_tf/locking; cp -r $RUN runs_snap$1/policy/dp_tf/locking; echo SNAP $1 at $s $(date); return; fi
    sleep 15
  done
}
snap 3000 & snap 6000 &
$T train policy --method dp_tf --task locking --data /work/runs/work3/data/store.h5 --out $RUN --resume --device cpu --set train_policy.steps=10000 && echo TRAINED dp_tf locking 10k $(date)
$T bench --methods dp_tf --tasks locking --trials 20 --seed-base 300000 --runs runs_steps10k --out results/steps10k/dp_tf-locking --workers 1
for s in 3000 6000; do $T bench --methods dp_tf --tasks locking --trials 20 --seed-base 300000 --runs runs_snap$s --out results/snap$s/dp_tf-locking --workers 1; done
echo LANE_N_DONE $(date)
