#!/usr/bin/env python3
"""The most and the mean number of `let` values live at once in one function of a generated
module, in statement order: a value is live from its statement to its last use, and an
entry of the result until the function's end (the array expression there reads them all).
With `stored`, each result entry dies at its own last use instead, as when it is stored into
the result where it is computed. Sines and cosines are not counted (live throughout).

    python3 live_values.py MODULE.rs mass_matrix [stored]

Only a function whose body is plain `let xN = ...;` statements and a final array is read
(not one split into pieces or written with scratch slots).
"""
import re
import sys


def main(path, name, stored):
    text = open(path).read()
    start = text.index("pub fn %s(" % name)
    body = text[start:text.index("\n        }\n", start)]
    statements = re.findall(r"let (x\d+) = (.*?);\n", body, flags=re.S)
    tail = body[body.index(";\n", body.rindex("let x")):]
    outputs = set(re.findall(r"x\d+", tail))
    uses = {}
    for n, (_, expr) in enumerate(statements):
        for used in re.findall(r"x\d+", expr):
            uses.setdefault(used, []).append(n)
    ends = [0] * (len(statements) + 2)
    for n, (var, _) in enumerate(statements):
        end = len(statements) if var in outputs and not stored else max(uses.get(var, [n]))
        ends[n] += 1
        ends[end] -= 1
    live = peak = total = 0
    for n in range(len(statements) + 1):
        live += ends[n]
        peak = max(peak, live)
        total += live
    print(f"{name}: {len(statements)} statements, {len(outputs)} result values, "
          f"at most {peak} live, {total / len(statements):.0f} on average")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], len(sys.argv) > 3 and sys.argv[3] == "stored")
