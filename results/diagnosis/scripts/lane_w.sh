#!/bin/bash
# lane W (repo4 = main with policy.vision.pose_weight, work3 store): camera DP+Tactile+Force at the cpu protocol with the
# auxiliary pose loss at weight $2 on task $1; waits for lane V's baseline of the same task to finish first
export PYTHONPATH=/work/runs/repo4/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
task=$1; w=$2
while ! grep -q LANE_V_DONE lane_v_$task.log; do sleep 20; done
$T train policy --method dp_tf --task $task --data /work/runs/work3/data/store.h5 --out runs_w$w/policy/dp_tf/$task --resume --device cpu --set policy.vision.pose_weight=$w && echo TRAINED dp_tf $task pose $w $(date)
$T bench --methods dp_tf --tasks $task --trials 20 --seed-base 300000 --runs runs_w$w --out results/w$w/dp_tf-$task --workers 1
echo LANE_W_DONE $task $w $(date)
