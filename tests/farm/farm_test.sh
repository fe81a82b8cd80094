#!/usr/bin/env bash
# The farm test (ctest -R farm): starts a real one-node Slurm cluster on localhost (Debian's
# slurm-wlm and munge, installed here when missing), runs a small scene and a small
# shadow-study sweep and a small dataset through `vitreo farm --slurm`, compares the outputs with a local run, and
# shuts the cluster down. Exit 77 (skip) only where Slurm cannot be installed or started;
# with VITREO_FARM_REQUIRED=1 (CI) that is a failure instead.
#   farm_test.sh VITREO_EXE SOURCE_DIR WORK_DIR
set -euo pipefail
vitreo="$1"; src="$2"; work="$3"
skip() {
  echo "farm test: SKIPPED: $*"
  if [ "${VITREO_FARM_REQUIRED:-0}" = 1 ]; then echo "farm test: required here (VITREO_FARM_REQUIRED=1)"; exit 1; fi
  exit 77
}

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
    echo "farm test: installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null 2>&1 ||
      { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null; } ||
      skip "cannot install slurm-wlm and munge"
  else
    skip "slurm-wlm and munge are not installed and this user cannot install them"
  fi
fi
[ "$(id -u)" -eq 0 ] || skip "starting slurmd needs root"

rm -rf "$work"; mkdir -p "$work/slurm/state" "$work/slurm/spool" "$work/slurm/log"
export MESA_SHADER_CACHE_DIR="$work/mesa-cache"
pids=()
cleanup() {
  for f in "$work"/slurm/*.pid; do [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true; done
  [ -n "${munge_started:-}" ] && kill "$(cat /run/munge/munged.pid 2>/dev/null)" 2>/dev/null || true
}
trap cleanup EXIT

# munge: a key owned by the munge user, its run folder, the daemon as user munge.
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2>/dev/null
  fi
  chown munge:munge /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
  runuser -u munge -- /usr/sbin/munged --force || skip "munged does not start"
  munge_started=1
  sleep 1
fi
munge -n | unmunge >/dev/null || skip "munge does not authenticate"

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) * 9 / 10 ))
conf="$work/slurm/slurm.conf"
# The daemons talk over 127.0.0.1, so the host name need not resolve (a container or chroot may
# not list it in /etc/hosts).
cat > "$conf" <<CONF
ClusterName=vitreo-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16917
SlurmdPort=16918
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/slurm/state
SlurmdSpoolDir=$work/slurm/spool
SlurmctldPidFile=$work/slurm/slurmctld.pid
SlurmdPidFile=$work/slurm/slurmd.pid
SlurmctldLogFile=$work/slurm/log/slurmctld.log
SlurmdLogFile=$work/slurm/log/slurmd.log
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf"
slurmctld -f "$conf" || skip "slurmctld does not start (see $work/slurm/log)"
slurmd -f "$conf" || skip "slurmd does not start (see $work/slurm/log)"
for i in $(seq 60); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %T | grep -q idle || skip "the node did not come up: $(sinfo 2>&1 | tail -1)"
echo "farm test: one-node cluster '$host' up"

wait_jobs() {  # waits until none of the given job ids is queued or running
  for i in $(seq 600); do
    [ -z "$(squeue -h -j "$(echo "$@" | tr ' ' ,)" 2>/dev/null)" ] && return 0
    sleep 1
  done
  echo "farm test: FAILED: jobs $* still queued after 600 s"; squeue; exit 1
}
ids() { grep -o 'job [0-9]*' | awk '{print $2}' | tr '\n' ' '; }

# 1. A sequence: simulate once, render blocks of frames in an array, check and summarise.
scene="$src/tests/tools/data/tiny.json"
jobs=$("$vitreo" farm "$scene" --slurm --tasks 2 -o "$work/farm-seq" | tee /dev/stderr | ids)
wait_jobs $jobs
"$vitreo" render "$scene" -o "$work/local-seq" --quiet
[ -f "$work/farm-seq/summary.json" ] || { echo "FAILED: no summary.json"; cat "$work"/farm-seq/slurm/logs/*; exit 1; }
for f in "$work"/local-seq/frame_*.png; do
  cmp "$f" "$work/farm-seq/frames/$(basename "$f")" || { echo "FAILED: $(basename "$f") differs"; exit 1; }
done
echo "farm test: sequence: $(ls "$work"/farm-seq/frames/frame_*.png | wc -l) frames byte-identical to the local run"

# A failed task re-run completes the work: remove a frame, re-run that block, check again.
rm "$work/farm-seq/frames/frame_0002.png" "$work/farm-seq/summary.json"
id=$(sbatch --parsable --array=1 "$work/farm-seq/slurm/render.sbatch")
wait_jobs "$id"
id=$(sbatch --parsable "$work/farm-seq/slurm/check.sbatch")
wait_jobs "$id"
cmp "$work/local-seq/frame_0002.png" "$work/farm-seq/frames/frame_0002.png"
[ -f "$work/farm-seq/summary.json" ]
echo "farm test: re-run task completed the sequence"

# 2. A shadow-study sweep: one array task per block of configurations, then the merge.
study="$src/scenes/shadow_study.json"
sweep=(--sweep tip_height=0.5:1.5:0.5 --size 160x120)
jobs=$("$vitreo" farm "$study" --slurm --tasks 2 "${sweep[@]}" -o "$work/farm-study" | tee /dev/stderr | ids)
wait_jobs $jobs
"$vitreo" shadow-study "$study" "${sweep[@]}" -o "$work/local-study" --quiet
cmp "$work/local-study/study.csv" "$work/farm-study/study.csv" ||
  { echo "FAILED: study.csv differs"; cat "$work"/farm-study/slurm/logs/*; exit 1; }
echo "farm test: sweep: study.csv byte-identical to the local run"

# 3. A dataset: one array task per block of frames, then the merge writes dataset.json and
# annotations.json; every file but the timings byte-identical to a local run.
vary=(--vary tip_height=uniform:0:4 --vary lamp_angle=normal:25:5 --vary gauge=choice:23,25,27
      --vary density=uniform:0:2 -n 100 --seed 9 --size 96x72)
jobs=$("$vitreo" farm "$study" --slurm --dataset --tasks 2 "${vary[@]}" -o "$work/farm-dataset" | tee /dev/stderr | ids)
wait_jobs $jobs
"$vitreo" dataset "$study" "${vary[@]}" -o "$work/local-dataset" --quiet
diff -r -x timings -x summary.json -x slurm -x .cache "$work/local-dataset" "$work/farm-dataset" ||
  { echo "FAILED: the farm's dataset differs"; cat "$work"/farm-dataset/slurm/logs/*; exit 1; }
echo "farm test: dataset: $(ls "$work"/farm-dataset/images | wc -l) frames and their labels byte-identical to the local run"
echo "farm test: PASSED"
