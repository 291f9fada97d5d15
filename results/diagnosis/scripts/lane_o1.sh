#!/bin/bash
# lane O (repo2, work3 store, runs_marks' world model): TacForeSight at 10k steps on adjustment swiping, a snapshot at 3000 of each run; starts when lane_n_swiping.log is done
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
until grep -q LANE_N_DONE lane_n_swiping.log; do sleep 30; done
mkdir -p runs_steps10k/wm runs_snap3000/wm; cp -rn runs_marks/wm/default runs_steps10k/wm/; [ -e runs_snap3000/wm/default ] || ln -s ../../runs_steps10k/wm/default runs_snap3000/wm/default
for t in adjustment swiping; do
  RUN=runs_steps10k/policy/tacforesight/$t
  ( while true; do s=$(/work/main/.venv/bin/python -c "import json; print(max([json.loads(l)['step'] for l in open('$RUN/metrics.jsonl') if 'val_loss' in l] or [0]))" 2>/dev/null); if [ "${s:-0}" -ge 3000 ]; then mkdir -p runs_snap3000/policy/tacforesight; rm -rf runs_snap3000/policy/tacforesight/$t; cp -r $RUN runs_snap3000/policy/tacforesight/$t; echo SNAP 3000 $t $(date); break; fi; sleep 15; done ) &
  $T train policy --method tacforesight --task $t --data /work/runs/work3/data/store.h5 --wm runs_steps10k/wm/default --out $RUN --resume --device cpu --set train_policy.steps=10000 && echo TRAINED ours $t 10k $(date)
  $T bench --methods tacforesight --tasks $t --trials 20 --seed-base 300000 --runs runs_steps10k --out results/steps10k/tacforesight-$t --workers 1
  $T bench --methods tacforesight --tasks $t --trials 20 --seed-base 300000 --runs runs_snap3000 --out results/snap3000/tacforesight-$t --workers 1
done
echo LANE_O_DONE $(date)
