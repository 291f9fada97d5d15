#!/bin/bash
# copy the experiment records (no weights) into main's results/diagnosis
DST=/work/main/results/diagnosis
mkdir -p $DST
cd /work/runs/exp
for d in results/*/*/; do
  [ -f $d/trials.jsonl ] || continue
  case $d in *latest*) continue;; esac
  name=${d#results/}; mkdir -p $DST/bench/$name
  cp $d/trials.jsonl $d/bench.json $DST/bench/$name/ 2>/dev/null
done
for f in $(find runs_base runs_frozen runs_dponly runs_marks runs_pose runs_steps10k runs_seed1 runs_seed2 runs_oseed1 runs_oseed2 runs_sseed1 runs_sseed2 runs_hist8 runs_v0 runs_w1 runs_w0.1 runs_w0 runs_protocol -name config.yaml -o -name metrics.jsonl | grep -v "/wm/"); do
  mkdir -p $DST/$(dirname $f); cp $f $DST/$f
done
for f in runs_base/wm/default/config.yaml runs_base/wm/default/metrics.jsonl runs_base/vision/default/config.yaml runs_base/vision/default/metrics.jsonl runs_pose/vision/pose/config.yaml runs_pose/vision/pose/metrics.jsonl; do
  [ -f $f ] && mkdir -p $DST/$(dirname $f) && cp $f $DST/$f
done
mkdir -p $DST/probe; cp probe/*.json probe/*.png probe/*.txt $DST/probe/ 2>/dev/null
cp results/spread*/*.json $DST/probe/ 2>/dev/null
mkdir -p $DST/scripts && cp lane_a.sh lane_b.sh lane_c.sh lane_d.sh lane_f.sh lane_g2.sh lane_h.sh lane_h2.sh lane_i.sh lane_j.sh lane_k.sh lane_l1.sh lane_l2.sh lane_m1.sh lane_m2.sh lane_n_swiping.sh lane_n_locking.sh lane_o1.sh lane_o2.sh lane_p.sh lane_q.sh lane_r.sh lane_s.sh lane_t.sh lane_u.sh lane_v.sh lane_w.sh lane_x.sh lane_x2.sh lane_y.sh worker.sh exp_preset.yaml prep.sh variants.py shadow.py summary.py summ.py paired.py collect_records.sh $DST/scripts/
du -sh $DST
