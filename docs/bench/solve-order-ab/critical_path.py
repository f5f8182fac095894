#!/usr/bin/env python3
"""The longest chain of dependent operations in one function of a generated module, from its
sines and cosines (taken as ready at time 0) to its slowest output, in cycles at Zen 4's
latencies: 3 for a multiplication, addition or subtraction, 4 for an `fma`, 1 for a negation,
20 for any other call. Prints the chain's length and the statements along it.

    python3 critical_path.py MODULE.rs forward_dynamics

MODULE.rs is a module as `dyngen generate` writes it (formatted). Only the function's own
body is read: a function split into pieces (over SPLIT_OPS operations) is counted piece by
piece, the public function being its last.
"""
import ast
import re
import sys

LATENCY = {"mul": 3, "add": 3, "fma": 4, "neg": 1, "call": 20}


def body_of(text, name):
    lines = text.split("\n")
    start = next(i for i, l in enumerate(lines) if re.match(r"\s*(pub )?fn %s\(" % name, l))
    sig_end = next(i for i in range(start, len(lines)) if lines[i].endswith("{"))
    indent = re.match(r"(\s*)", lines[start]).group(1)
    end = next(i for i in range(sig_end + 1, len(lines)) if lines[i] == indent + "}")
    return "\n".join(lines[sig_end + 1:end]), indent


def main(path, name):
    body, indent = body_of(open(path).read(), name)
    statements = re.findall(r"let (x\d+) = (.*?);\n", body + "\n", flags=re.S)
    ready = {}

    def time(node):
        if isinstance(node, ast.Name):
            return ready.get(node.id, 0)
        if isinstance(node, (ast.Constant, ast.Subscript)):
            return 0
        if isinstance(node, ast.UnaryOp):
            return time(node.operand) + LATENCY["neg"]
        if isinstance(node, ast.BinOp):
            return max(time(node.left), time(node.right)) + LATENCY["add"]
        if isinstance(node, ast.Call):
            if isinstance(node.func, ast.Name) and node.func.id == "fma":
                return max(time(a) for a in node.args) + LATENCY["fma"]
            return max([time(a) for a in node.args] + [0]) + LATENCY["call"]
        raise ValueError(ast.dump(node))

    for var, expr in statements:
        ready[var] = time(ast.parse("(" + " ".join(expr.split()) + ")", mode="eval").body)
    tail = body[body.rindex("\n" + indent + "    ["):]
    outputs = [o for o in re.findall(r"x\d+", tail) if o in ready]
    worst = max(outputs, key=lambda o: ready[o])
    print(f"{name}: {len(statements)} statements, longest chain {ready[worst]} cycles")
    exprs = dict(statements)
    chain, var = [], worst
    while var in exprs:
        chain.append(f"{var}:{ready[var]}")
        inputs = [d for d in re.findall(r"x\d+", exprs[var]) if d in ready]
        if not inputs:
            break
        var = max(inputs, key=lambda d: ready[d])
    print("  " + " <- ".join(chain))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
