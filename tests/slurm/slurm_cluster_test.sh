#!/usr/bin/env bash
# tests/slurm/slurm_cluster_test.sh PEABODY PROJECT_ROOT
#
# Starts a single-node Slurm cluster on localhost (munged, slurmctld, slurmd;
# a minimal slurm.conf without cgroups, everything in a fresh temporary
# folder), renders the demo shot scenes/shot/shot.env (frames 0-96) through
# scripts/slurm/render-array.sbatch as a 4-task job array, and checks that
#   - every task ends COMPLETED with ExitCode 0:0,
#   - every frame 0..96 is present and byte-identical (cmp), EXR and PNG, to
#     the same frames rendered locally in one process with a different thread
#     count (peabody writes no date or render time unless --stamp, and records
#     peabody:scene as an absolute path, so identical renders give identical
#     files),
#   - no temporary file is left in the shared folder,
#   - a task whose frame fails exits 1 and, requeued (RequeueExitHold=1, then
#     scontrol release), renders only the missing frame (--resume), while a
#     task beyond the last frame exits 0 doing nothing,
#   - bad input fails the task with ExitCode 2:0 and is not requeued.
#
# Exit status: 0 pass, 1 failure, 77 skipped, with the reason printed after
# "SKIPPED:", which says which of the two it is: "Slurm is not installed"
# (a tool missing) or "this machine cannot run the cluster" (not root, or a
# daemon exits as it starts, as slurmd does in a chroot). A daemon that keeps
# running but does not serve (no munge socket, slurmctld not answering, the
# node never idle) is this test's set-up failing, so it fails. Every daemon started is stopped on exit. PEABODY_SLURM_KEEP=1
# keeps the temporary folder.

set -uo pipefail
export PATH=/usr/sbin:/sbin:/usr/bin:/bin:$PATH

if (($# != 2)); then
    echo "usage: $0 PEABODY PROJECT_ROOT" >&2
    exit 2
fi
peabody=$(realpath -- "$1")
root=$(realpath -- "$2")
scene=$root/scenes/shot/shot.env
sbatch_script=$root/scripts/slurm/render-array.sbatch
first=0 last=96 chunk=25 tasks=4
render_args=(--res 160x90 --spp 2)
start_seconds=$SECONDS

T=
ctld_pid='' slurmd_pid='' munged_pid=''

log() { echo "[$((SECONDS - start_seconds))s] $*"; }

tail_logs() {
    local f
    for f in "$@"; do
        [[ -s $f ]] || continue
        echo "--- $(basename "$f") (last lines):"
        tail -n 15 "$f"
    done
}

skip() {
    echo "SKIPPED: $*"
    exit 77
}

fail() {
    echo "FAILED: $*" >&2
    if [[ -n $T && -d $T/work ]]; then
        echo "--- job logs:" >&2
        for f in "$T"/work/*.out; do
            [[ -f $f ]] || continue
            echo "--- $(basename "$f"):" >&2
            tail -n 8 "$f" >&2
        done
        tail_logs "$T"/log/slurmctld.log "$T"/log/slurmd.log >&2
    fi
    exit 1
}

# PID runs (a zombie, exited but not yet reaped, does not count).
alive() {
    [[ -n $1 && -r /proc/$1/stat ]] || return 1
    local stat
    stat=$(<"/proc/$1/stat") 2>/dev/null || return 1
    stat=${stat##*) }
    [[ ${stat:0:1} != Z ]]
}

# stop PID...: SIGTERM, then SIGKILL after 5 s; waits (bounded) for them to go.
stop() {
    local pid i left
    for pid in "$@"; do alive "$pid" && kill -TERM "$pid" 2>/dev/null; done
    for ((i = 0; i < 70; ++i)); do
        left=()
        for pid in "$@"; do alive "$pid" && left+=("$pid"); done
        ((${#left[@]})) || return 0
        ((i == 50)) && kill -KILL "${left[@]}" 2>/dev/null
        sleep 0.1
    done
}

# Processes that carry this cluster's SLURM_CONF in their environment: the
# daemons, slurmstepd and the job's processes (nothing else has that path).
cluster_pids() {
    local e pid
    for e in /proc/[0-9]*/environ; do
        pid=${e#/proc/}
        pid=${pid%/environ}
        ((pid == $$ || pid == BASHPID)) && continue
        if tr '\0' '\n' 2>/dev/null <"$e" | grep -qxF "SLURM_CONF=$T/slurm.conf"; then
            echo "$pid"
        fi
    done
}

cleanup() {
    local status=$? i
    set +e
    trap - EXIT
    if [[ -n $T ]]; then
        if alive "$ctld_pid"; then
            # Cancel what still runs and let slurmd end it, then stop both.
            squeue -h -o %A 2>/dev/null | sort -u | xargs -r scancel 2>/dev/null
            for ((i = 0; i < 100; ++i)); do
                [[ -z $(squeue -h -o %A 2>/dev/null) ]] && break
                sleep 0.1
            done
            scontrol shutdown >/dev/null 2>&1
            for ((i = 0; i < 100; ++i)); do
                alive "$ctld_pid" || alive "$slurmd_pid" || break
                sleep 0.1
            done
        fi
        stop "$slurmd_pid" "$ctld_pid"
        # shellcheck disable=SC2046 # one pid a word
        stop $(cluster_pids)
        stop "$munged_pid"
        wait 2>/dev/null # reap the daemons, children of this script
        if [[ ${PEABODY_SLURM_KEEP:-0} == 1 ]]; then
            echo "kept $T"
        else
            rm -rf -- "$T"
        fi
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'exit 143' TERM
trap 'exit 130' INT

# --- Can Slurm run here? ---------------------------------------------------
((EUID == 0)) || skip "this machine cannot run the cluster: not root (the test runs slurmctld, slurmd and munged as root with SlurmUser=root)"
for tool in munged mungekey slurmctld slurmd sbatch scontrol squeue sinfo scancel; do
    command -v "$tool" >/dev/null || skip "Slurm is not installed: $tool not found (install slurm-wlm and munge: scripts/install-deps)"
done
[[ -x $peabody ]] || fail "peabody binary '$peabody' is not executable"
[[ -f $scene ]] || fail "no demo shot at $scene"
[[ -f $sbatch_script ]] || fail "no $sbatch_script"

T=$(mktemp -d "${TMPDIR:-/tmp}/peabody-slurm.XXXXXX") || fail "cannot create a temporary folder"
# munged wants its socket path searchable by everyone.
chmod 0711 "$T"
mkdir -p "$T"/{munge,state,spool,log,work,farm,local}

# --- munge -------------------------------------------------------------------
key=$T/munge/munge.key
if ! mungekey --create --keyfile="$key" >"$T/log/mungekey.out" 2>&1; then
    dd if=/dev/urandom of="$key" bs=1 count=1024 status=none || fail "cannot create a munge key"
fi
chmod 0400 "$key"
socket=$T/munge/munge.socket
# In the foreground (-F) as a child of this script, which reaps it.
munged -F --socket="$socket" --key-file="$key" --pid-file="$T/munge/munged.pid" \
    --log-file="$T/log/munged.log" --seed-file="$T/munge/munged.seed" >"$T/log/munged.out" 2>&1 &
munged_pid=$!
for ((i = 0; i < 100; ++i)); do
    alive "$munged_pid" || skip "this machine cannot run the cluster: munged exited at start: $(tail_logs "$T/log/munged.out" "$T/log/munged.log")"
    [[ -S $socket ]] && break
    sleep 0.1
done
[[ -S $socket ]] || fail "munged runs but has no socket after 10 s: $(tail_logs "$T/log/munged.out" "$T/log/munged.log")"
log "munged up (pid $munged_pid)"

# --- slurm.conf --------------------------------------------------------------
node=$(hostname -s) || fail "hostname -s failed"
# This machine as slurmd sees it, so that the node is never drained for a
# CPU-count mismatch; RealMemory well under the real amount (not enforced).
hw=$(slurmd -C 2>/dev/null | head -n 1)
field() { sed -n "s/.*\b$1=\([0-9]\+\).*/\1/p" <<<"$hw"; }
cpus=$(field CPUs) mem=$(field RealMemory)
[[ -n $cpus ]] || cpus=$(nproc --all)
[[ -n $mem ]] || mem=2048
topology="CPUs=$cpus"
for f in Boards SocketsPerBoard CoresPerSocket ThreadsPerCore; do
    v=$(field $f)
    [[ -n $v ]] && topology+=" $f=$v"
done
mem=$((mem / 2 < 1024 ? mem / 2 : 1024))
((mem > 0)) || mem=1

# Two free TCP ports below the ephemeral range: not listening now.
listening=" "
while read -r _ local _ st _; do
    [[ $st == 0A ]] && listening+="$((16#${local##*:})) "
done < <(cat /proc/net/tcp /proc/net/tcp6 2>/dev/null)
ctld_port=
for ((i = 0; i < 200; ++i)); do
    p=$((20000 + RANDOM % 12000))
    if [[ $listening != *" $p "* && $listening != *" $((p + 1)) "* ]]; then
        ctld_port=$p
        break
    fi
done
[[ -n $ctld_port ]] || fail "no free TCP port found"
slurmd_port=$((ctld_port + 1))

export SLURM_CONF=$T/slurm.conf
cat >"$SLURM_CONF" <<EOF
# Single-node test cluster of tests/slurm/slurm_cluster_test.sh
ClusterName=peabodytest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MailProg=/bin/true
KillWait=5
MinJobAge=600
# A task that exits 1 (some frame failed) is requeued and held, for the test
# to release once the failure's cause is gone.
RequeueExitHold=1
NodeName=$node NodeAddr=127.0.0.1 $topology RealMemory=$mem State=UNKNOWN
PartitionName=peabody Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

# --- slurmctld and slurmd ----------------------------------------------------
slurmctld -D -f "$SLURM_CONF" >"$T/log/slurmctld.out" 2>&1 &
ctld_pid=$!
for ((i = 0; i < 150; ++i)); do
    alive "$ctld_pid" || skip "this machine cannot run the cluster: slurmctld exited at start: $(tail_logs "$T/log/slurmctld.out" "$T/log/slurmctld.log")"
    scontrol ping 2>/dev/null | grep -q 'is UP' && break
    sleep 0.2
done
scontrol ping 2>/dev/null | grep -q 'is UP' ||
    fail "slurmctld runs but does not answer after 30 s: $(tail_logs "$T/log/slurmctld.out" "$T/log/slurmctld.log")"
log "slurmctld up (pid $ctld_pid, port $ctld_port)"

slurmd -D -N "$node" -f "$SLURM_CONF" >"$T/log/slurmd.out" 2>&1 &
slurmd_pid=$!
state=
for ((i = 0; i < 300; ++i)); do
    alive "$slurmd_pid" || skip "this machine cannot run the cluster: slurmd exited at start: $(tail_logs "$T/log/slurmd.out" "$T/log/slurmd.log")"
    state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null | head -n 1)
    [[ $state == idle ]] && break
    sleep 0.2
done
[[ $state == idle ]] ||
    fail "slurmd runs but node $node is '$state', not idle, after 60 s: $(scontrol show node "$node" 2>&1 | grep -E 'State|Reason') $(tail_logs "$T/log/slurmd.log" "$T/log/slurmctld.log")"
log "slurmd up (pid $slurmd_pid), node $node idle: $topology"

# --- helpers on jobs ---------------------------------------------------------
# submit ARGS...: sbatch the render script with this test's settings; prints
# the array job id. PEABODY_* come from the environment (--export=ALL).
submit() {
    local out
    out=$(PEABODY=$peabody PEABODY_SCENE=${scene_override:-$scene} \
        PEABODY_OUTPUT="$T/farm/shot.####.exr" PEABODY_FIRST=$first PEABODY_LAST=$last \
        PEABODY_CHUNK=$chunk PEABODY_ARGS="${render_args[*]}" \
        sbatch --parsable --cpus-per-task=1 --chdir="$T/work" --output="$T/work/%x-%A_%a.out" "$@" \
        "$sbatch_script" -o "$T/farm/shot.####.png" --progress json 2>&1) || fail "sbatch failed: $out"
    echo "${out%%;*}"
}

# records JOB: one line per array task, "TASK STATE EXITCODE RESTARTS".
records() {
    scontrol -o show job "$1" 2>/dev/null | while read -r line; do
        local t s e r
        t=$(sed -n 's/.*\bArrayTaskId=\([0-9]\+\).*/\1/p' <<<"$line")
        s=$(sed -n 's/.*\bJobState=\([A-Z_]\+\).*/\1/p' <<<"$line")
        e=$(sed -n 's/.*\bExitCode=\([0-9:]\+\).*/\1/p' <<<"$line")
        r=$(sed -n 's/.*\bRestarts=\([0-9]\+\).*/\1/p' <<<"$line")
        echo "$t $s $e $r"
    done | sort -n
}

# wait_for JOB SECONDS PREDICATE: polls until PREDICATE (a function taking
# the records on stdin) succeeds; fails on timeout.
wait_for() {
    local job=$1 limit=$2 pred=$3 deadline=$((SECONDS + $2))
    while ((SECONDS < deadline)); do
        records "$job" | $pred && return 0
        alive "$ctld_pid" && alive "$slurmd_pid" || fail "a Slurm daemon died while job $job ran"
        sleep 0.5
    done
    fail "job $job not done after ${limit} s: $(squeue -j "$job" 2>&1; records "$job")"
}
# All tasks finished (no PENDING, RUNNING, ... state left).
all_final() {
    local t s rest n=0
    while read -r t s rest; do
        ((++n))
        case $s in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | PREEMPTED | BOOT_FAIL | DEADLINE | SPECIAL_EXIT) ;; *) return 1 ;; esac
    done
    ((n > 0))
}

# Anything in the shared folder but frames (temporary files, say).
strays() { find "$T/farm" -mindepth 1 ! -regex '.*/shot\.[0-9][0-9][0-9][0-9]\.\(exr\|png\)' -printf '%f ' | head -c 300; }

frame_name() { printf 'shot.%04d.%s' "$1" "$2"; }

# check_frames A B: frames A..B of the farm, EXR and PNG, are byte-identical
# to the local render; otherwise fails naming every differing file and
# showing cmp's first differing byte of the first few.
check_frames() {
    local f ext a b differs=() shown=''
    for ((f = $1; f <= $2; ++f)); do
        for ext in exr png; do
            a=$T/farm/$(frame_name "$f" $ext) b=$T/local/$(frame_name "$f" $ext)
            [[ -f $a ]] || fail "frame $f: $a is missing"
            [[ -f $b ]] || fail "frame $f: $b (local render) is missing"
            cmp -s "$a" "$b" || differs+=("$(frame_name "$f" $ext)")
        done
    done
    ((${#differs[@]} == 0)) && return 0
    for f in "${differs[@]:0:3}"; do
        shown+=$'\n'"  $(cmp "$T/farm/$f" "$T/local/$f" 2>&1)"
    done
    fail "${#differs[@]} files of frames $1-$2 are not byte-identical to the local render: ${differs[*]}${shown}"
}

# --- the render --------------------------------------------------------------
job=$(submit --array=0-$((tasks - 1)) --job-name=shot) || exit 1
log "submitted array job $job: $tasks tasks of $chunk frames, frames $first-$last, ${render_args[*]}"

# The reference: the same frames in one local process, with another thread
# count than the tasks' 1.
# In the background, so that a SIGTERM to this script is handled at once.
"$peabody" render "$scene" -o "$T/local/shot.####.exr" -o "$T/local/shot.####.png" --frames "$first-$last" \
    "${render_args[@]}" -t 2 -q >"$T/log/local.out" 2>&1 &
wait $! || fail "the local render failed: $(tail -n 5 "$T/log/local.out")"
log "local render done"

wait_for "$job" 180 all_final
mapfile -t recs < <(records "$job")
((${#recs[@]} == tasks)) || fail "job $job has ${#recs[@]} task records, expected $tasks: ${recs[*]}"
for ((i = 0; i < tasks; ++i)); do
    read -r t s e r <<<"${recs[i]}"
    [[ $t == "$i" && $s == COMPLETED && $e == 0:0 ]] ||
        fail "task ${job}_$i: expected COMPLETED with ExitCode 0:0, got '${recs[i]}' (task state exit restarts)"
done
log "all $tasks tasks COMPLETED, ExitCode 0:0"

check_frames "$first" "$last"
n=$(find "$T/farm" -type f | wc -l)
((n == 2 * (last - first + 1))) || fail "the shared folder holds $n files, expected $((2 * (last - first + 1)))"
[[ -z $(strays) ]] || fail "the shared folder holds more than frames: $(strays)"
log "frames $first-$last present, EXR and PNG byte-identical to the local render"

# --- a failed frame: exit 1, requeue, only that frame is rendered again --------
# Frame 30 cannot be written while a folder stands under its name; 31 can.
# Task 4 lies beyond the last frame. A missing scene is bad input: exit 2.
for f in 30 31; do rm -f "$T/farm/$(frame_name $f png)" "$T/farm/$(frame_name $f exr)"; done
mkdir "$T/farm/$(frame_name 30 png)"
retry=$(submit --array=1,4 --job-name=retry) || exit 1
scene_override=$T/missing.env
bad=$(submit --array=0 --job-name=bad) || exit 1
unset scene_override
log "submitted job $retry (tasks 1 and 4, frame 30 blocked) and job $bad (a missing scene)"

held() { # task 1 held after exiting 1, task 4 done
    local t s e r ok=0
    while read -r t s e r; do
        [[ $t == 1 && $s == SPECIAL_EXIT ]] && ((++ok))
        [[ $t == 4 && $s == COMPLETED ]] && ((++ok))
    done
    ((ok == 2))
}
wait_for "$retry" 60 held
mapfile -t recs < <(records "$retry")
[[ ${recs[0]} == "1 SPECIAL_EXIT 1:0 1" ]] ||
    fail "task ${retry}_1 with a failed frame: expected SPECIAL_EXIT (held by RequeueExitHold=1) with ExitCode 1:0, got '${recs[0]}'"
[[ ${recs[1]} == "4 COMPLETED 0:0 0" ]] || fail "task ${retry}_4 beyond the last frame: expected COMPLETED 0:0, got '${recs[1]}'"
grep -q '"frame":30,.*"status":"failed"' "$T/work/retry-${retry}_1.out" || fail "task ${retry}_1's log has no failure of frame 30"
log "task 1 exited 1 on frame 30 and is held for requeue; task 4 exited 0 with nothing to do"

rmdir "$T/farm/$(frame_name 30 png)"
scontrol release "${retry}_1" || fail "scontrol release ${retry}_1 failed"
# A requeued job is eligible only some time after the requeue: start it now.
scontrol update JobId="${retry}_1" StartTime=now || fail "scontrol update StartTime=now failed"
wait_for "$retry" 60 all_final
mapfile -t recs < <(records "$retry")
[[ ${recs[0]} == "1 COMPLETED 0:0 1" ]] || fail "requeued task ${retry}_1: expected COMPLETED 0:0 after 1 restart, got '${recs[0]}'"
rerun=$(sed -n '/restart 1:/,$p' "$T/work/retry-${retry}_1.out")
rendered=$(grep -o '"frame":[0-9]*,[^}]*"status":"rendered"' <<<"$rerun" | sed 's/"frame":\([0-9]*\),.*/\1/' | tr '\n' ' ')
skipped=$(grep -c '"status":"skipped"' <<<"$rerun")
[[ $rendered == "30 " && $skipped == $((chunk - 1)) ]] ||
    fail "the requeued task rendered frames '${rendered}' and skipped $skipped; expected frame 30 only, $((chunk - 1)) skipped"
check_frames 25 49
n=$(find "$T/farm" -type f | wc -l)
((n == 2 * (last - first + 1))) || fail "after the requeue the shared folder holds $n files"
[[ -z $(strays) ]] || fail "after the requeue the shared folder holds more than frames: $(strays)"
log "requeued task 1 rendered only frame 30 (skipped $skipped), COMPLETED 0:0; frames 25-49 byte-identical"

wait_for "$bad" 60 all_final
mapfile -t recs < <(records "$bad")
[[ ${recs[0]} == "0 FAILED 2:0 0" ]] || fail "task ${bad}_0 with a missing scene: expected FAILED with ExitCode 2:0 and no restart, got '${recs[0]}'"
log "bad input: FAILED with ExitCode 2:0, not requeued"

log "PASSED: $((last - first + 1)) frames through Slurm ($tasks tasks), EXR and PNG byte-identical to the local render"
exit 0
