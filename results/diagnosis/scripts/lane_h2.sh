#!/bin/bash
# lane H2 (repo, old store; Adjustment's data is unchanged): camera DP+T+F on Adjustment, 10k steps, snapshots of the
# run at steps 3000 and 6000 of that schedule (each a checkpoint of the same run: EMA weights, the cosine not at its end)
export PYTHONPATH=/work/runs/repo/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
RUN=runs_steps10k/policy/dp_tf/adjustment
snap() {   # copy the run when its saved checkpoint is at step $1
  while true; do
    s=$(/work/main/.venv/bin/python -c "import json,sys; print(max([json.loads(l)['step'] for l in open('$RUN/metrics.jsonl') if 'val_loss' in l] or [0]))" 2>/dev/null)
    if [ "${s:-0}" -ge $1 ]; then mkdir -p runs_snap$1/policy/dp_tf; rm -rf runs_snap$1/policy/dp_tf/adjustment; cp -r $RUN runs_snap$1/policy/dp_tf/adjustment; echo SNAP $1 at $s $(date); return; fi
    sleep 15
  done
}
snap 3000 & snap 6000 &
$T train policy --method dp_tf --task adjustment --data /work/runs/work/data/store.h5 --out $RUN --resume --device cpu --set train_policy.steps=10000 && echo TRAINED camera dp_tf adjustment 10k $(date)
$T bench --methods dp_tf --tasks adjustment --trials 20 --seed-base 300000 --runs runs_steps10k --out results/steps10k/dp_tf-adjustment --workers 1
echo LANE_H2_DONE $(date)
