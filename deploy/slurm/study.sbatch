#!/usr/bin/env bash
# One shard of an egolab study per array task: sbatch --array=0-$((N-1)) study.sbatch SCENARIO...
# (deploy/slurm/submit does this and queues the merge). The array's task ids are the shards:
# shard K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN of N = the array's size.
#
# Environment: EGOLAB (the binary, default egolab on PATH), EGOLAB_PARTIALS (the folder of
# partials on a file system every node sees, default ./partials), EGOLAB_STUDY_FLAGS (more
# flags for egolab study, e.g. "--episodes 1000 --presets pvrcnn-like").
#SBATCH --job-name=egolab-study
#SBATCH --cpus-per-task=1
#SBATCH --output=egolab-study-%A_%a.out
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as an array job: sbatch --array=0-(N-1) study.sbatch SCENARIO...}"
k=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))
n=${SLURM_ARRAY_TASK_COUNT:?}
partials=${EGOLAB_PARTIALS:-partials}
mkdir -p "$partials"
# shellcheck disable=SC2086 # the extra flags are words
"${EGOLAB:-egolab}" study "$@" ${EGOLAB_STUDY_FLAGS:-} --shard "$k/$n" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --quiet --out "$partials/shard-$k-of-$n.partial"
