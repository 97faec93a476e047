#!/bin/bash
# SPDX-License-Identifier: GPL-3.0-or-later
#
# The job array of scripts/studyJobs.py under a real Slurm: a one-node cluster on this
# machine (Debian's slurmctld + slurmd + munge, as root), three serial loopCase tasks
# submitted with sbatch, one np-2 task run by mpirun inside its allocation, a finished task
# resubmitted (a no-op), and collect. A manual check, not a ctest: it installs packages and
# starts daemons (stopped again at the end, by their pid files). docs/benchmarks.md,
# "Past one machine", has its result.
#
#   tests/foamCoupling/slurmLocal.sh [WORK]     (default /tmp/snapfoam-slurm; needs ./Allwmake)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
. "$ROOT/scripts/environment.sh"
WORK="${1:-/tmp/snapfoam-slurm}"
export LD_LIBRARY_PATH="$SNAPFOAM_BUILD_DIR/src/foamCoupling${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

command -v slurmctld >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    slurmctld slurmd slurm-client munge
rm -rf "$WORK" && mkdir -p "$WORK/state" "$WORK/spool"
host="$(hostname)"
cat > "$WORK/slurm.conf" <<EOF
ClusterName=snapfoam
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=$(nproc) RealMemory=8000 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$WORK/slurm.conf"
mkdir -p /run/munge && chown munge:munge /run/munge
pgrep -x munged >/dev/null || su -s /bin/sh munge -c /usr/sbin/munged
slurmctld && slurmd
trap 'kill $(cat "$WORK/slurmd.pid" "$WORK/slurmctld.pid" 2>/dev/null) 2>/dev/null || true' EXIT
for _ in $(seq 30); do sinfo -h -o %T 2>/dev/null | grep -q idle && break; sleep 1; done

cp -r "$ROOT/tests/foamCoupling/loopCase" "$WORK/case"
echo '[{"q": [0, 0, 0], "U": 1}, {"q": [0, 0, 0], "U": 1.5}, {"q": [0, 0, 0], "U": 2}]' > "$WORK/serial.json"
echo '[{"q": [0, 0, 0], "U": 2.5}]' > "$WORK/mpi.json"
sj=("$SNAPFOAM_PYTHON" "$ROOT/scripts/studyJobs.py")
"${sj[@]}" prepare "$WORK/case" --points "$WORK/serial.json" --mesh-level coarse --mem 1G --time 00:10:00 \
    --jobs "$WORK/serial"
"${sj[@]}" prepare "$WORK/case" --points "$WORK/mpi.json" --mesh-level coarse --np 2 --mem 1G --time 00:10:00 \
    --jobs "$WORK/mpi"
sbatch --wait "$WORK/serial/array.sbatch"
sbatch --wait "$WORK/mpi/array.sbatch"
sbatch --wait --array=1 "$WORK/serial/array.sbatch"       # finished: the task exits at once
grep -q "task 1: already finished" "$WORK/serial/logs/task-0001.out"
grep -q "nProcs : 2" "$WORK/mpi/work/0000/log.simpleFoam"
"${sj[@]}" collect "$WORK/serial"
"${sj[@]}" collect "$WORK/mpi"
echo "slurmLocal: 3 serial tasks and one np-2 task ran under Slurm $(sinfo -V | cut -d' ' -f2), the resubmitted" \
     "finished task did not run again, 4 solves collected into $WORK/case/postProcessing/aeroStore/solves.json"
