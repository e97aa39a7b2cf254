#!/usr/bin/env bash
# The merge of an egolab study's shards: sbatch --dependency=afterok:JOB merge.sbatch N REPORT_DIR
# (deploy/slurm/submit queues it after the array). Refuses, naming them, missing or foreign
# shards.
#SBATCH --job-name=egolab-merge
#SBATCH --output=egolab-merge-%j.out
set -euo pipefail
n=${1:?usage: merge.sbatch N REPORT_DIR}
out=${2:?usage: merge.sbatch N REPORT_DIR}
partials=${EGOLAB_PARTIALS:-partials}
shards=()
for ((k = 0; k < n; k++)); do
    shards+=("$partials/shard-$k-of-$n.partial")
done
"${EGOLAB:-egolab}" merge "${shards[@]}" --out "$out"
