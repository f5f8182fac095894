#!/usr/bin/env bash
# Derivative benchmarks: RUNS (default 3) interleaved runs of bench (header-only
# Pinocchio) and bench_casadi (CasADi generated C) on ur5 and panda_arm.
#   ./run_bench_deriv.sh [OUT.jsonl]     (default results-deriv/peers-derivatives.jsonl)
# after setup.sh, make_robots.py, make_endframe.py, SKIP_LINKED=1 ./build.sh and
# ./build_casadi.sh ur5 panda_arm.
# Output: all raw JSON lines, in run order (run 1 bench, run 1 casadi, run 2 ...);
# per-run files results-deriv/run<k>_{bench,casadi}.jsonl; machine.txt.
# Env: RUNS=3 BATCHES=15 MIN_BATCH_MS=20 STATES=1000 BUILD=/tmp/peers-build/pinocchio
#      ROBOTS="ur5 panda_arm"
#      ALGOS_PIN / ALGOS_CAS: algo lists (defaults below: the four derivative /
#      frame algos plus rnea, aba, crba as same-run baselines)
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
BUILD="${BUILD:-/tmp/peers-build/pinocchio}"
RUNS="${RUNS:-3}"
ARGS=(--states "${STATES:-1000}" --batches "${BATCHES:-15}" --min-batch-ms "${MIN_BATCH_MS:-20}")
ALGOS_PIN="${ALGOS_PIN:-rnea_derivatives,aba_derivatives,frame_jacobian,frame_bias_acceleration,rnea,aba,crba}"
ALGOS_CAS="${ALGOS_CAS:-rnea_derivatives,aba_derivatives,frame_jacobian,frame_bias_acceleration,rnea,aba,crba_full}"
OUTD="$HERE/results-deriv"
OUT="${1:-$OUTD/peers-derivatives.jsonl}"
mkdir -p "$OUTD"
rm -f "$OUTD"/run*_*.jsonl
MODELS=()
for r in ${ROBOTS:-ur5 panda_arm}; do MODELS+=("$HERE/robots/$r.pinmodel"); done

{
    echo "date: $(date -u +%FT%TZ)"
    echo "host: $(uname -srm), $(nproc) cpus, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2-)"
    echo "loadavg before: $(cat /proc/loadavg)"
    echo "busy processes before (ps, >5% cpu):"
    ps -eo pid,pcpu,etime,comm --sort=-pcpu | awk 'NR==1 || $2>5'
    g++ --version | head -1
} > "$OUTD/machine.txt"

# background sampler: every 2 s, the processes (other than our benchmarks) using
# >5% CPU -> results-deriv/cpu_samples.txt (to tell whether another build ran)
(
    while true; do
        ps -eo pid,pcpu,etime,comm --sort=-pcpu \
            | awk -v t="$(date -u +%T)" 'NR>1 && $2>5 && $4!="bench" && $4!="bench_casadi" && $4!="ps" {print t, $0}'
        sleep 2
    done
) > "$OUTD/cpu_samples.txt" 2>/dev/null &
SAMPLER=$!
trap 'kill "$SAMPLER" 2>/dev/null || true' EXIT

for k in $(seq 1 "$RUNS"); do
    echo "[run $k/$RUNS] bench (header-only Pinocchio)"
    "$BUILD/bench" "${ARGS[@]}" --algos "$ALGOS_PIN" "${MODELS[@]}" > "$OUTD/run${k}_bench.jsonl"
    echo "loadavg after run $k bench: $(cat /proc/loadavg)" >> "$OUTD/machine.txt"
    echo "[run $k/$RUNS] bench_casadi (CasADi generated C)"
    "$BUILD/bench_casadi" "${ARGS[@]}" --algos "$ALGOS_CAS" "${MODELS[@]}" > "$OUTD/run${k}_casadi.jsonl"
    echo "loadavg after run $k casadi: $(cat /proc/loadavg)" >> "$OUTD/machine.txt"
done
kill "$SAMPLER" 2>/dev/null || true
trap - EXIT
{
    echo "other processes >5% CPU seen by the 2-s sampler during the runs: $(wc -l < "$OUTD/cpu_samples.txt") samples"
    awk '{print $5}' "$OUTD/cpu_samples.txt" | sort | uniq -c
    echo "busy processes after (ps, >5% cpu):"
    ps -eo pid,pcpu,etime,comm --sort=-pcpu | awk 'NR==1 || $2>5'
} >> "$OUTD/machine.txt"
: > "$OUT"
for k in $(seq 1 "$RUNS"); do
    cat "$OUTD/run${k}_bench.jsonl" "$OUTD/run${k}_casadi.jsonl" >> "$OUT"
done
echo "wrote $OUT ($(wc -l < "$OUT") lines)"
