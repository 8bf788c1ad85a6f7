#!/bin/bash
# render-array.sbatch: render a frame range with peabody as a Slurm job array.
#
# Array task i renders chunk i of the range, frames
#   FIRST + i*CHUNK .. min(FIRST + (i+1)*CHUNK - 1, LAST)
# with `peabody render SCENE -o OUTPUT --frames A-B --resume`, into a shared
# folder. Submit with --array=0-(N-1), N = ceil((LAST - FIRST + 1) / CHUNK);
# a task whose chunk lies beyond LAST exits 0 doing nothing.
#
# Configuration, from the environment (sbatch passes the submitting shell's
# environment by default, or use --export=ALL,NAME=VALUE,...):
#   PEABODY          the peabody binary (default: peabody on PATH)
#   PEABODY_SCENE    the environment file (.env)                    required
#   PEABODY_OUTPUT   output pattern with #### or %04d, e.g.
#                    /shared/shot/shot.####.exr                     required
#   PEABODY_FIRST    first frame of the range                       default 0
#   PEABODY_LAST     last frame of the range                        required
#   PEABODY_CHUNK    frames per array task                          default 10
#   PEABODY_THREADS  render threads (default: SLURM_CPUS_PER_TASK, else 0 =
#                    every core peabody can see)
#   PEABODY_ARGS     extra `peabody render` options, split on spaces
#                    (e.g. "--res 1920x1080 --spp 64")
# Arguments after the script name are passed to `peabody render` verbatim
# (after PEABODY_ARGS): use them for values with spaces or commas, which
# --export cannot carry, and for further outputs (-o shot.####.png).
#
# Example: 97 frames, 25 a task, 4 tasks:
#   PEABODY=/opt/peabody/bin/peabody PEABODY_SCENE=/shared/shot/shot.env \
#   PEABODY_OUTPUT=/shared/out/shot.####.exr PEABODY_FIRST=0 PEABODY_LAST=96 \
#   PEABODY_CHUNK=25 sbatch --array=0-3 --cpus-per-task=8 \
#     scripts/slurm/render-array.sbatch --res 1920x1080 --spp 64
#
# Exit status: peabody's, passed through (exec): 0 every frame of the chunk is
# whole on disk, 1 some frame failed (the others are written), 2 bad input or
# bad configuration, 128+signal when stopped (143: SIGTERM from scancel,
# preemption or the time limit). Frames already complete are skipped
# (--resume), so requeueing or resubmitting a task (scontrol requeue JOB_TASK,
# sbatch --array=2,5 ..., or RequeueExitHold=1 / RequeueExit=1 in slurm.conf)
# renders only what is missing. Writes are atomic, and the files do not
# depend on chunking or threads (byte-identical without --stamp). See
# docs/farm.md.
#
#SBATCH --job-name=peabody
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=peabody-%A_%a.out
#SBATCH --ntasks=1

set -u

die() {
    echo "render-array.sbatch: $*" >&2
    exit 2
}

is_uint() { [[ $1 =~ ^[0-9]+$ ]]; }

peabody=${PEABODY:-peabody}
scene=${PEABODY_SCENE:-}
output=${PEABODY_OUTPUT:-}
first=${PEABODY_FIRST:-0}
last=${PEABODY_LAST:-}
chunk=${PEABODY_CHUNK:-10}
task=${SLURM_ARRAY_TASK_ID:-}

command -v "$peabody" >/dev/null || die "no peabody binary '$peabody' (set PEABODY)"
[[ -n $scene ]] || die "PEABODY_SCENE is not set"
[[ -n $output ]] || die "PEABODY_OUTPUT is not set"
[[ -n $last ]] || die "PEABODY_LAST is not set"
[[ -n $task ]] || die "SLURM_ARRAY_TASK_ID is not set: submit with sbatch --array=0-N"
is_uint "$first" || die "PEABODY_FIRST must be a frame number, not '$first'"
is_uint "$last" || die "PEABODY_LAST must be a frame number, not '$last'"
is_uint "$chunk" && ((10#$chunk > 0)) || die "PEABODY_CHUNK must be a positive number, not '$chunk'"
is_uint "$task" || die "SLURM_ARRAY_TASK_ID must be a number, not '$task'"
first=$((10#$first)) last=$((10#$last)) chunk=$((10#$chunk)) task=$((10#$task))
((first <= last)) || die "PEABODY_FIRST ($first) is after PEABODY_LAST ($last)"

a=$((first + task * chunk))
b=$((a + chunk - 1))
((b > last)) && b=$last
if ((a > last)); then
    echo "render-array.sbatch: task $task: chunk starts at frame $a, after the last frame $last: nothing to do"
    exit 0
fi

threads=${PEABODY_THREADS:-${SLURM_CPUS_PER_TASK:-0}}
read -r -a extra <<<"${PEABODY_ARGS:-}"

echo "render-array.sbatch: job ${SLURM_ARRAY_JOB_ID:-?}_${task} on $(hostname -s), restart ${SLURM_RESTART_COUNT:-0}: frames $a-$b of $first-$last"
exec "$peabody" render "$scene" -o "$output" --frames "$a-$b" --resume -t "$threads" "${extra[@]}" "$@"
