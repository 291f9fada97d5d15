#!/usr/bin/env bash
# Table II seeds on one tokenizer: the end-to-end wrench model (seed 0) against wrench and none predictors
# trained on its frozen tokenizer (seeds 0 and 1), 300 steps each as the end-to-end one, held-out episodes.
set -euo pipefail
W=/work/runs/s23x; cd $W/shared
export PYTHONPATH=/work/main/src OMP_NUM_THREADS=1
TFS="/work/main/.venv/bin/python -m tfs_cli"
$TFS eval wm --ckpt runs/wm/default --data data/store.h5 --split valid --json runs/wm/default/eval.json > /dev/null
for c in wrench none; do for s in 0 1; do
  out=runs/wm/$c-shared-seed$s
  [ -e $out/eval.json ] || { $TFS train wm --data data/store.h5 --condition $c --tokenizer runs/wm/default --out $out \
     --set train_wm.steps=300 --set train_wm.seed=$s --no-latents > $W/bias.$c.$s.log 2>&1
     $TFS eval wm --ckpt $out --data data/store.h5 --split valid --json $out/eval.json > /dev/null; }
done; done
for f in runs/wm/default runs/wm/*-shared-seed*; do /work/main/.venv/bin/python -c "
import json,sys; d=json.load(open('$f/eval.json')); print('$f', {k: round(v,4) for k,v in d.items() if isinstance(v,float)})"; done
