#!/usr/bin/env bash
# One frame rendered across nodes as tiles, merged bit for bit (docs/slurm.md).
#
#   scripts/slurm/durer-frame.sbatch SCENE OUT.exr TILES [durer render options...]
#
# Run it (or sbatch it) on a login node: it submits an array of TILES tasks, task I running
# `durer render SCENE --tile I/TILES -o TILEDIR/tile-I.exr [options]`, and a merge job that
# starts when every tile succeeded (--dependency=afterok) and runs
# `durer merge TILEDIR/tile-*.exr -o OUT.exr`. The merged image is the one
# `durer render SCENE [options] -o OUT.exr` gives, bit for bit. A requeued tile task renders
# its tile again; a tile is written to a temporary and renamed, so none is ever half there.
#
# Environment: DURER (the durer binary; default: durer on PATH), DURER_TILES (the tiles'
# folder; default OUT's name with .tiles), DURER_SBATCH (more sbatch options for the tile
# array, e.g. "--cpus-per-task=16"). Everything must be on a file system every node sees.
#SBATCH --job-name=durer-frame
#SBATCH --requeue
#SBATCH --open-mode=append
set -euo pipefail

case "${DURER_SLURM_STEP:-submit}" in
  submit)
    if [ $# -lt 3 ]; then
      echo "usage: $0 SCENE OUT.exr TILES [durer render options...]" >&2
      exit 2
    fi
    scene=$(realpath "$1")
    out=$(realpath -m "$2")
    tiles=$3
    shift 3
    case "$tiles" in '' | *[!0-9]* | 0) echo "$0: TILES must be a positive integer, not '$tiles'" >&2; exit 2 ;; esac
    [ -f "$scene" ] || { echo "$0: $scene: no such scene" >&2; exit 2; }
    folder=$(realpath -m "${DURER_TILES:-${out%.*}.tiles}")
    mkdir -p "$folder"
    script=$(realpath "$0")
    durer=$(command -v "${DURER:-durer}") || { echo "$0: ${DURER:-durer}: not found" >&2; exit 2; }
    # shellcheck disable=SC2086
    array=$(sbatch --parsable ${DURER_SBATCH:-} --array="0-$((tiles - 1))" --requeue \
      --output="$folder/slurm-%A_%a.out" --chdir="$(pwd)" \
      --export="ALL,DURER_SLURM_STEP=tile,DURER=$durer,DURER_TILES=$folder,DURER_TILE_COUNT=$tiles" \
      "$script" "$scene" "$@")
    array=${array%%;*}
    merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --job-name=durer-merge \
      --output="$folder/slurm-%j-merge.out" --chdir="$(pwd)" \
      --export="ALL,DURER_SLURM_STEP=merge,DURER=$durer,DURER_TILES=$folder,DURER_TILE_COUNT=$tiles" \
      "$script" "$out")
    merge=${merge%%;*}
    echo "durer-frame: tiles $array ($tiles tasks), merge job $merge -> $out"
    ;;
  tile)
    scene=$1
    shift
    exec "$DURER" render "$scene" --tile "${SLURM_ARRAY_TASK_ID}/${DURER_TILE_COUNT}" \
      -o "$DURER_TILES/tile-${SLURM_ARRAY_TASK_ID}.exr" "$@"
    ;;
  merge)
    out=$1
    list=()
    for ((i = 0; i < DURER_TILE_COUNT; i++)); do list+=("$DURER_TILES/tile-$i.exr"); done
    exec "$DURER" merge "${list[@]}" -o "$out"
    ;;
  *)
    echo "$0: DURER_SLURM_STEP='$DURER_SLURM_STEP' is not submit, tile or merge" >&2
    exit 2
    ;;
esac
