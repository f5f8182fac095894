#!/usr/bin/env bash
# Build bench_regressor (header-only) exactly like build.sh builds bench:
#   g++ -std=c++17 -O3 -march=native -DNDEBUG, same defines/includes/warnings.
# Single g++ process at nice 19 (the machine has 2 cores).
# Output: $BUILD/bench_regressor (default /tmp/peers-build/pinocchio), log in $BUILD/bench_regressor.log
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
VENV="${VENV:-/tmp/peers-venv}"
BUILD="${BUILD:-/tmp/peers-build/pinocchio}"
CXX="${CXX:-g++}"
SITE="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
P="$SITE/cmeel.prefix"
[ -d "$P/include/pinocchio" ] || { echo "no pinocchio headers in $P; run setup.sh" >&2; exit 1; }
[ -d "$P/include/eigen3" ] || { echo "no Eigen headers in $P/include/eigen3; run setup.sh (cmeel-eigen)" >&2; exit 1; }
mkdir -p "$BUILD"
DEFS="-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12"
INCS="-isystem $P/include/eigen3 -isystem $P/include"
STD="-std=c++17"
WARN="-Wno-stringop-overread -Wno-array-bounds"
FLAGS="-O3 -march=native -DNDEBUG"
echo "[build] bench_regressor (header-only): $CXX $STD $FLAGS"
# shellcheck disable=SC2086
nice -n 19 $CXX $STD $FLAGS $WARN $DEFS $INCS -DBENCH_FLAGS="\"$FLAGS\"" \
    "$HERE/bench_regressor.cpp" -o "$BUILD/bench_regressor" > "$BUILD/bench_regressor.log" 2>&1 \
    || { tail -40 "$BUILD/bench_regressor.log"; exit 1; }
if nm -C --undefined-only "$BUILD/bench_regressor" | grep -q "pinocchio::"; then
    echo "[build] WARNING: bench_regressor has undefined pinocchio symbols" >&2
else
    echo "[build] bench_regressor: no undefined pinocchio:: symbols (header-only)"
fi
ldd "$BUILD/bench_regressor" | grep -i pinocchio || true
echo "[build] done: $BUILD/bench_regressor"
