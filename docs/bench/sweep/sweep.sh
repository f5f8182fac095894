#!/usr/bin/env bash
# The example-robot-data sweep of docs/RELIABILITY.md ("Every URDF generated"): each URDF of
# tests/fixtures/example-robot-data through `dyngen generate` (release CLI, default
# functions, f64), with `--base floating` for the legged robots, humanoids and aerial robots
# (as example-robot-data's loaders give them a free-flyer), then `cargo build --release` of
# a crate holding only that module (libm prebuilt); a file that is refused gets its first
# error, located. Prints the markdown table. Usage, from the workspace root:
#   bash docs/bench/sweep/sweep.sh            (about 20 minutes on 2 cores)
set -euo pipefail
root=$(pwd)
work=${WORK:-/tmp/dyngen-sweep}
mkdir -p "$work"
cargo build -q --release -p dyngen --features cli
dyngen="$root/target/release/dyngen"
erd=tests/fixtures/example-robot-data
# The folders whose robots float (legged, humanoid, aerial); talos_left_arm.urdf is an arm.
floating='^(a1|alexander|anymal_b_simple|anymal_c_simple|b1|bolt|borinot|centauro|g1|go1|go2|hector|hextilt|human|hyq|icub|iris|laikago|quadruped|romeo|simple_humanoid|solo|talos_data)'
crate="$work/crate"
mkdir -p "$crate/src"
cat > "$crate/Cargo.toml" <<TOML
[package]
name = "sweep"
version = "0.0.0"
edition = "2021"
[dependencies]
libm = "0.2"
[workspace]
TOML
echo "" > "$crate/src/lib.rs"
(cd "$crate" && cargo build -q --release)
printf "| file | base | DOF | generate (s) | lines | release build (s) | or refused: the first error |\n"
printf "|---|---|---:|---:|---:|---:|---|\n"
find "$erd" -name '*.urdf' | sort | while read -r path; do
  name=${path#"$erd"/}
  base=fixed
  if [[ $name =~ $floating ]] && [[ $name != */talos_left_arm.urdf ]]; then base=floating; fi
  start=$(date +%s.%N)
  if ! "$dyngen" generate "$path" --base "$base" -o "$crate/src/robot.rs" 2> "$work/stderr"; then
    first=$(grep -m1 -E '^[^ ].*: error: ' "$work/stderr" | sed "s|^$erd/||; s/|/\\\\|/g")
    echo "| $name | $base | - | - | - | - | $first |"
    continue
  fi
  gen=$(echo "$(date +%s.%N) - $start" | bc)
  dof=$(grep -m1 -o 'pub const DOF: usize = [0-9]*' "$crate/src/robot.rs" | grep -o '[0-9]*$')
  echo '#![allow(clippy::all)] include!("robot.rs");' > "$crate/src/lib.rs"
  touch "$crate/src/lib.rs"
  /usr/bin/time -f "%e" -o "$work/time" cargo build -q --release --manifest-path "$crate/Cargo.toml"
  echo "| $name | $base | $dof | $(printf %.2f "$gen") | $(wc -l < "$crate/src/robot.rs") | $(cat "$work/time") | |"
done
