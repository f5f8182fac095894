#!/usr/bin/env bash
# Compile-time table of docs/RELIABILITY.md: for each description, the time `dyngen
# generate` takes (release CLI), the module's size, and the debug and release compile time
# and peak memory of a crate holding only that module (libm prebuilt, so the numbers are
# the module's own). Usage, from the workspace root:
#   bash docs/bench/compile-time/measure.sh [DESCRIPTION...]   (default: the table's rows)
# Extra `dyngen generate` options go in $GENERATE_OPTIONS (e.g. "--functions all").
set -euo pipefail
root=$(pwd)
work=${WORK:-/tmp/dyngen-compile-time}
mkdir -p "$work"
cargo build -q --release -p dyngen --features cli
dyngen="$root/target/release/dyngen"
erd=tests/fixtures/example-robot-data
if [ $# -eq 0 ]; then
  for n in 6 12 24 48; do python3 docs/bench/compile-time/chain.py $n > "$work/chain$n.toml"; done
  set -- "$work/chain6.toml" "$work/chain12.toml" "$work/chain24.toml" "$work/chain48.toml" \
    examples/robots/panda_arm.urdf "$erd/talos_data/robots/talos_full_v2.urdf" \
    "$erd/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf"
fi
crate="$work/crate"
mkdir -p "$crate/src"
cat > "$crate/Cargo.toml" <<TOML
[package]
name = "compile-time"
version = "0.0.0"
edition = "2021"
[dependencies]
libm = "0.2"
[workspace]
TOML
echo "" > "$crate/src/lib.rs"
(cd "$crate" && cargo build -q && cargo build -q --release)
printf "| robot | DOF | generate (s) | lines | KiB | debug (s) | debug peak (MiB) | release (s) | release peak (MiB) |\n"
printf "|---|---|---|---|---|---|---|---|---|\n"
for path in "$@"; do
  stem=$(basename "$path"); stem=${stem%.*}
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  "$dyngen" generate "$path" -o "$crate/src/robot.rs" ${GENERATE_OPTIONS:-} 2>/dev/null
  gen=$(echo "$(date +%s.%N) - $start" | bc)
  dof=$(grep -m1 -o 'pub const DOF: usize = [0-9]*' "$crate/src/robot.rs" | grep -o '[0-9]*$')
  echo '#![allow(clippy::all)] include!("robot.rs");' > "$crate/src/lib.rs"
  row="| $stem | $dof | $(printf %.2f "$gen") | $(wc -l < "$crate/src/robot.rs") | $(( $(stat -c %s "$crate/src/robot.rs") / 1024 ))"
  for profile in dev release; do
    touch "$crate/src/lib.rs"
    /usr/bin/time -f "%e %M" -o "$work/time" cargo build -q --profile $profile --manifest-path "$crate/Cargo.toml"
    read -r secs kib < "$work/time"
    row="$row | $secs | $(( kib / 1024 ))"
  done
  echo "$row |"
done
