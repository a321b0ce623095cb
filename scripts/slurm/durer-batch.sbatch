#!/usr/bin/env bash
# A durer batch manifest as a Slurm job array (docs/slurm.md).
#
#   scripts/slurm/durer-batch.sbatch MANIFEST TASKS [durer batch options...]
#
# Run it (or sbatch it) on a login node: it submits TASKS array tasks, each
# `durer batch MANIFEST --shard auto --resume --log LOGS/task-<id>.jsonl [options]`, and a job
# that runs after all of them (afterany) and puts their logs into LOGS/batch.jsonl, every line
# naming its task. It prints both job ids. A task that is requeued (node failure, scancel and
# `scontrol requeue`) renders its share again and --resume skips every output already written:
# outputs are written to a temporary and renamed, so none is ever half there.
#
# Environment: DURER (the durer binary; default: durer on PATH), DURER_LOGS (default
# ./durer-logs), DURER_SBATCH (more sbatch options for the array, e.g. "--cpus-per-task=16
# --partition=render"). The manifest, its scenes, outputs and LOGS must be on a file system
# every node sees, at the same path.
#SBATCH --job-name=durer-batch
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

case "${DURER_SLURM_STEP:-submit}" in
  submit)
    if [ $# -lt 2 ]; then
      echo "usage: $0 MANIFEST TASKS [durer batch options...]" >&2
      exit 2
    fi
    manifest=$(realpath "$1")
    tasks=$2
    shift 2
    case "$tasks" in '' | *[!0-9]* | 0) echo "$0: TASKS must be a positive integer, not '$tasks'" >&2; exit 2 ;; esac
    [ -f "$manifest" ] || { echo "$0: $manifest: no such manifest" >&2; exit 2; }
    logs=$(realpath -m "${DURER_LOGS:-durer-logs}")
    mkdir -p "$logs"
    # The script's own path: inside a job, $0 is Slurm's copy, which sbatch can read too.
    script=$(realpath "$0")
    durer=$(command -v "${DURER:-durer}") || { echo "$0: ${DURER:-durer}: not found" >&2; exit 2; }
    # shellcheck disable=SC2086
    array=$(sbatch --parsable ${DURER_SBATCH:-} --array="0-$((tasks - 1))" --requeue \
      --output="$logs/slurm-%A_%a.out" --chdir="$(pwd)" \
      --export="ALL,DURER_SLURM_STEP=task,DURER=$durer,DURER_LOGS=$logs" \
      "$script" "$manifest" "$@")
    array=${array%%;*}
    collect=$(sbatch --parsable --dependency="afterany:$array" --job-name=durer-batch-logs \
      --output="$logs/slurm-%j-logs.out" --chdir="$(pwd)" \
      --export="ALL,DURER_SLURM_STEP=logs,DURER_LOGS=$logs,DURER_TASK_COUNT=$tasks" "$script")
    collect=${collect%%;*}
    echo "durer-batch: array $array ($tasks tasks), logs job $collect -> $logs/batch.jsonl"
    ;;
  task)
    manifest=$1
    shift
    exec "$DURER" batch "$manifest" --shard auto --resume --log "$DURER_LOGS/task-${SLURM_ARRAY_TASK_ID}.jsonl" "$@"
    ;;
  logs)
    # Every task's lines (each carries "task" and "shard"), in task order, into one file,
    # written to a temporary and renamed.
    out="$DURER_LOGS/batch.jsonl"
    : > "$out.tmp"
    for ((i = 0; i < DURER_TASK_COUNT; i++)); do
      if [ -f "$DURER_LOGS/task-$i.jsonl" ]; then cat "$DURER_LOGS/task-$i.jsonl" >> "$out.tmp"; fi
    done
    mv "$out.tmp" "$out"
    echo "durer-batch: $(wc -l < "$out") log lines in $out"
    ;;
  *)
    echo "$0: DURER_SLURM_STEP='$DURER_SLURM_STEP' is not submit, task or logs" >&2
    exit 2
    ;;
esac
