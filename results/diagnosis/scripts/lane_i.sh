#!/bin/bash
# lane I (repo2): TacForeSight on Wiping-P with the wiped marks (work3 store), the same world model (a copy: its
# latents file is per store), after lane A ends
while ! grep -q LANE_A_DONE /work/runs/exp/lane_a2.log; do sleep 20; done
export PYTHONPATH=/work/runs/repo2/src MUJOCO_GL=egl OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
T="/work/main/.venv/bin/python -m tfs_cli"
cd /work/runs/exp
W=/work/runs/work3/data
$T train policy --method tacforesight --task wiping_p --data $W/store.h5 --wm runs_marks/wm/default --out runs_marks/policy/tacforesight/wiping_p --resume --device cpu && echo TRAINED ours wiping_p $(date)
$T bench --methods tacforesight --tasks wiping_p --trials 20 --seed-base 300000 --runs runs_marks --out results/marks/tacforesight-wiping_p --workers 1
echo LANE_I_DONE $(date)
