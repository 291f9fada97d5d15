#!/bin/bash
# a lane that runs the first line of queue.txt (removed under a lock) until the queue is empty; log: worker_<name>.log
cd /work/runs/exp
name=$1
while true; do
  job=$(flock queue.lock -c 'line=$(head -1 queue.txt); [ -n "$line" ] && sed -i 1d queue.txt; echo "$line"')
  [ -z "$job" ] && break
  echo "START $job $(date)"
  bash -c "$job"
  echo "END $job $(date)"
done
echo WORKER_DONE $(date)
