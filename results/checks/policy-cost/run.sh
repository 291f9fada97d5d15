#!/usr/bin/env bash
# Paired check of the cheaper policy defaults: before = small_cnn 16-32-64-128 and 3000 policy steps
# (the defaults until 77529b5), after = 8-16-32-64 and 1500 steps. Same store, same world model, same bench seeds.
set -euo pipefail
W=/work/runs/s23x; cd $W
export PYTHONPATH=$W/repo/src OMP_NUM_THREADS=1 MUJOCO_GL=egl
TFS="/work/main/.venv/bin/python -m tfs_cli"
log() { echo "$(date -u +%H:%M:%S) $*" >> $W/stages.log; }
mkdir -p shared/data shared/runs/wm before/runs after/runs
for arm in before after; do ln -sfn $W/shared/data $arm/data; ln -sfn $W/shared/runs/wm $arm/runs/wm; done
cd shared
for t in insertion swiping swiping_p; do
  [ -e data/$t.done ] || { log "collect $t"; $TFS collect --task $t --episodes 150 --out data/$t --workers 2 --resume; touch data/$t.done; }
done
[ -e data/store.h5 ] || { log convert; $TFS convert data/insertion data/swiping data/swiping_p --to store --out data/store.h5; }
cd $W
job() {  # arm method setting
  local arm=$1 m=$2 s=$3 sets=()
  [ $arm = before ] && sets=(--set "policy.vision.widths=[16,32,64,128]" --set train_policy.steps=3000) || sets=(--set train_policy.steps=1500)
  local out=$W/$arm/runs/policy/$m/$s
  [ -e $out.done ] && return 0
  if [ $m = tacforesight ]; then while [ ! -e $W/shared/runs/wm/default.done ]; do sleep 20; done; fi
  log "train $arm $m $s"; cd $W/$arm
  local resume=(); [ -d $out ] && resume=(--resume)
  $TFS train policy --method $m --task $s --data data/store.h5 --out $out "${sets[@]}" "${resume[@]}" > $W/$arm.$m.$s.log 2>&1
  touch $out.done; log "trained $arm $m $s"
}
wm() {
  [ -e $W/shared/runs/wm/default.done ] && return 0
  log "train wm"; cd $W/shared; local resume=(); [ -d runs/wm/default ] && resume=(--resume)
  $TFS train wm --data data/store.h5 --condition wrench --out runs/wm/default --set train_wm.steps=300 "${resume[@]}" > $W/wm.log 2>&1
  touch runs/wm/default.done; log "trained wm"
}
export -f job wm log; export W TFS
printf '%s\n' "wm" "job before dp insertion" "job before dp swiping_p" "job before tacforesight insertion" \
  "job before tacforesight swiping_p" "job after dp insertion" "job after dp swiping_p" "job after tacforesight insertion" \
  "job after tacforesight swiping_p" | xargs -P 2 -I{} bash -c "{}"
bench() {
  cd $W/$1; [ -e results.done ] && return 0; log "bench $1"
  local resume=(); [ -e results/trials.jsonl ] && resume=(--resume)
  $TFS bench --methods dp,tacforesight --tasks insertion,swiping_p --trials 20 --out results --workers 1 "${resume[@]}" > $W/bench.$1.log 2>&1
  touch results.done; log "benched $1"
}
export -f bench
printf '%s\n' before after | xargs -P 2 -I{} bash -c "bench {}"
log done
