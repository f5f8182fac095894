#!/usr/bin/env python3
"""Write an N-joint serial chain as a dyngen TOML description (stdout).

The compile-time table of docs/RELIABILITY.md measures chains of 6, 12, 24 and 48
revolute joints. Each joint's axis cycles z, y, x and each link has an offset COM and
a full (off-diagonal) inertia tensor, so no product folds away: the generated code is
as large as a real robot's of that length.
"""
import sys

n = int(sys.argv[1])
axes = ["[0, 0, 1]", "[0, 1, 0]", "[1, 0, 0]"]
out = [f'[robot]\nname = "chain{n}"\ngravity = [0, 0, -9.81]\n', '[[link]]\nname = "base"\n']
for i in range(1, n + 1):
    m = 2.0 - 1.5 * i / n
    out.append(
        f'[[link]]\nname = "link{i}"\nmass = {m:.4f}\ncom = [0.02, 0.01, 0.1]\n'
        f"inertia = {{ ixx = {0.02 * m:.5f}, iyy = {0.018 * m:.5f}, izz = {0.01 * m:.5f}, "
        f"ixy = {0.001 * m:.5f}, ixz = {-0.0005 * m:.5f}, iyz = {0.0007 * m:.5f} }}\n"
    )
for i in range(1, n + 1):
    parent = "base" if i == 1 else f"link{i - 1}"
    origin = "" if i == 1 else 'origin = { xyz = [0.01, 0.02, 0.2], rpy = [0.1, 0, 0] }\n'
    out.append(
        f'[[joint]]\nname = "joint{i}"\ntype = "revolute"\nparent = "{parent}"\n'
        f'child = "link{i}"\n{origin}axis = {axes[i % 3]}\n'
    )
print("\n".join(out))
