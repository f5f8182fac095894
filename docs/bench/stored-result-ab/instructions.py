#!/usr/bin/env python3
"""Instructions and stack accesses (operands on %rsp or %rbp: spills, reloads and the
sines' and cosines' array) of generated functions in a disassembly, old module beside new.

    objdump -d --no-show-raw-insn -C target/release/libmz.rlib > all.s
    python3 instructions.py all.s panda,solo,talos mass_matrix,regressor

Modules are named ROBOT_old and ROBOT_new; a function's pieces and cases (its `_impl`
module) are summed.
"""
import re
import sys


def main(path, robots, functions):
    current, stats = None, {}
    for line in open(path):
        header = re.match(r"^[0-9a-f]+ <(.*)>:", line)
        if header:
            current = header.group(1)
            stats[current] = [0, 0]
        elif current and re.match(r"^\s+[0-9a-f]+:\s", line):
            stats[current][0] += 1
            stats[current][1] += "rsp" in line or "rbp" in line
    for robot in robots:
        for function in functions:
            row = []
            for version in ["old", "new"]:
                pattern = rf"(\w+::)?{robot}_{version}::{function}_impl::"
                counted = [s for k, s in stats.items() if re.match(pattern, k)]
                row.append([sum(s[0] for s in counted), sum(s[1] for s in counted)])
            (old, old_stack), (new, new_stack) = row
            if old:
                print(f"{robot:6s} {function:28s} old {old:6d} instructions {old_stack:5d} stack"
                      f"   new {new:6d} {new_stack:5d}   {new / old:.3f} {new_stack / max(1, old_stack):.3f}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2].split(","), sys.argv[3].split(","))
