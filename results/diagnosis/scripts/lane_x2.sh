#!/bin/bash
# lane X (repo4, work3 store): METHOD on TASK at the cpu protocol with policy.vision.pose_weight W, training seed S,
# into runs_w<W>/policy/M/TASK[-seed<S>], benched on the experiment seeds 300000+; usage: lane_x.sh METHOD TASK W [S] [WAIT_FOR_LOG]
export PYTHONPATH=/work/runs/repo4/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
m=$1; task=$2; w=$3; s=${4:-0}; wait=$5
if [ -n "$wait" ]; then while ! grep -q "_DONE" $wait 2>/dev/null; do sleep 20; done; fi
runs=runs_w$w; cell=$task; [ "$s" != 0 ] && cell=$task-seed$s
wm=""; [ "$m" = tacforesight ] && wm="--wm /work/runs/exp/runs_marks/wm/default"
$T train policy --method $m --task $task --data /work/runs/work3/data/store.h5 --out $runs/policy/$m/$cell --resume --device cpu $wm --set policy.vision.pose_weight=$w --set train_policy.seed=$s && echo TRAINED $m $task pose $w seed $s $(date)
$T bench --methods $m --tasks $task --trials 20 --seed-base 300000 --train-seed $s --runs $runs --out results/w$w-seed$s/$m-$task --workers 1
echo LANE_X_DONE $m $task $w $s $(date)
