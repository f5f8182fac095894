#!/usr/bin/env bash
# CasADi code-generation peer.
#   ./build_casadi.sh [robot ...]      (default: every robots/*.pinmodel)
# 1. builds casadi_gen (Pinocchio templates with Scalar = casadi::SX, linked
#    against libcasadi.so from the `casadi` PyPI wheel; ~4 min, done once)
# 2. for each robot: generates $BUILD/casadi/<robot>_cg.{c,h} and compiles the
#    C with gcc -O3 -march=native -DNDEBUG
# 3. links the timing harness bench_casadi.cpp with all of them
#    -> $BUILD/bench_casadi   (~2 min: it also instantiates Pinocchio<double>
#    header-only to check the generated code)
# Run:  $BUILD/bench_casadi robots/<robot>.pinmodel ...
# Derivative functions: for robots with robots/<robot>.endframe (make_endframe.py)
# casadi_gen also writes <robot>_cgd_<algo>.c (rnea_derivatives, aba_derivatives,
# frame_jacobian, frame_bias_acceleration); each is compiled separately and its
# size and gcc wall time go to $BUILD/casadi/<robot>_cgd_build.jsonl.
set -euo pipefail
HERE="$(cd "$(dirname "$0")" && pwd)"
VENV="${VENV:-/tmp/peers-venv}"
BUILD="${BUILD:-/tmp/peers-build/pinocchio}"
CXX="${CXX:-g++}"
CC="${CC:-gcc}"
SITE="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
P="$SITE/cmeel.prefix"
CAS="$SITE/casadi"
[ -f "$CAS/include/casadi/casadi.hpp" ] || { echo "casadi C++ headers missing in $CAS (pip install casadi)" >&2; exit 1; }
mkdir -p "$BUILD/casadi"
DEFS="-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12"
INCS="-isystem $P/include/eigen3 -isystem $P/include"
WARN="-Wno-stringop-overread -Wno-array-bounds"

if [ ! -x "$BUILD/casadi_gen" ] || [ "$HERE/casadi_gen.cpp" -nt "$BUILD/casadi_gen" ] || [ "$HERE/pinmodel.hpp" -nt "$BUILD/casadi_gen" ] || [ "$HERE/endframe.hpp" -nt "$BUILD/casadi_gen" ]; then
    echo "[casadi] building casadi_gen (slow: Pinocchio instantiated for casadi::SX)"
    t0=$(date +%s.%N)
    # shellcheck disable=SC2086
    $CXX -std=c++17 -O1 $WARN $DEFS $INCS -isystem "$CAS/include" "$HERE/casadi_gen.cpp" \
        -o "$BUILD/casadi_gen" -L"$CAS" -Wl,-rpath,"$CAS" -lcasadi > "$BUILD/casadi_gen.log" 2>&1 \
        || { tail -50 "$BUILD/casadi_gen.log"; exit 1; }
    echo "[casadi] casadi_gen built in $(echo "$(date +%s.%N) - $t0" | bc) s"
fi
CASV="$("$VENV/bin/python" -c 'import casadi; print(casadi.__version__)')"

FLAGS="-O3 -march=native -DNDEBUG"
ROBOTS=("$@")
if [ ${#ROBOTS[@]} -eq 0 ]; then
    for f in "$HERE"/robots/*.pinmodel; do ROBOTS+=("$(basename "$f" .pinmodel)"); done
fi
REG="$BUILD/casadi/cg_registry.h"
: > "$REG.tmp"
OBJS=()
LIST=""
DLIST=""
DALGOS="rnea_derivatives aba_derivatives frame_jacobian frame_bias_acceleration"
for r in "${ROBOTS[@]}"; do
    echo "[casadi] $r: generating C"
    rm -f "$BUILD/casadi/${r}"_cgd_*
    t0=$(date +%s.%N)
    "$BUILD/casadi_gen" "$HERE/robots/$r.pinmodel" "$BUILD/casadi" | tee "$BUILD/casadi/${r}_cg_stats.jsonl"
    echo "[casadi] $r: casadi_gen ran in $(echo "$(date +%s.%N) - $t0" | bc) s"
    echo "[casadi] $r: $CC $FLAGS ${r}_cg.c"
    $CC $FLAGS -c "$BUILD/casadi/${r}_cg.c" -o "$BUILD/casadi/${r}_cg.o"
    echo "#include \"${r}_cg.h\"" >> "$REG.tmp"
    OBJS+=("$BUILD/casadi/${r}_cg.o")
    LIST="$LIST X($r)"
    if [ -f "$BUILD/casadi/${r}_cgd_rnea_derivatives.c" ]; then
        : > "$BUILD/casadi/${r}_cgd_build.jsonl"
        for a in $DALGOS; do
            b="$BUILD/casadi/${r}_cgd_$a"
            echo "[casadi] $r: $CC $FLAGS ${r}_cgd_$a.c ($(wc -c < "$b.c") bytes)"
            t0=$(date +%s.%N)
            $CC $FLAGS -c "$b.c" -o "$b.o"
            dt=$(echo "$(date +%s.%N) - $t0" | bc)
            text=$(size -A "$b.o" | awk '$1==".text"{print $2}')
            printf '{"robot":"%s","algo":"%s","c_bytes":%d,"c_lines":%d,"gcc_seconds":%.2f,"obj_text_bytes":%d,"flags":"%s"}\n' \
                "$r" "$a" "$(wc -c < "$b.c")" "$(wc -l < "$b.c")" "$dt" "$text" "$FLAGS" \
                | tee -a "$BUILD/casadi/${r}_cgd_build.jsonl"
            echo "#include \"${r}_cgd_$a.h\"" >> "$REG.tmp"
            OBJS+=("$b.o")
        done
        DLIST="$DLIST XD($r)"
    fi
done
echo "#define CG_ROBOTS$LIST" >> "$REG.tmp"
echo "#define CGD_ROBOTS$DLIST" >> "$REG.tmp"
mv "$REG.tmp" "$REG"
echo "[casadi] harness bench_casadi for:${LIST}; derivatives for:${DLIST}"
t0=$(date +%s.%N)
# shellcheck disable=SC2086
$CXX -std=c++17 $FLAGS $WARN $DEFS $INCS -I"$BUILD/casadi" \
    -DCASADI_VERSION_STRING_="\"$CASV\"" -DBENCH_FLAGS="\"$FLAGS\"" \
    "$HERE/bench_casadi.cpp" "${OBJS[@]}" -o "$BUILD/bench_casadi"
echo "[casadi] bench_casadi built in $(echo "$(date +%s.%N) - $t0" | bc) s"
echo "[casadi] done"
