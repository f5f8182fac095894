#!/usr/bin/env python3
"""Drafts the peers table from measured data (system python3, no packages), into
docs/bench/summary.md: docs/PERFORMANCE.md is kept by hand from the files under docs/bench
(its sections record sittings this script knows nothing of), and takes what it needs from
the draft.

Inputs: the raw output of `cargo bench -p generated` (argument 1), the peers' JSON lines
(docs/bench/peers.jsonl, from shared/peers/pinocchio's bench and bench_casadi) and
`dyngen stats` of every bundled robot (argument 2). Writes docs/bench/dyngen-criterion.txt
and docs/bench/summary.md.

    RUSTFLAGS="-C target-cpu=native" cargo bench -p generated > /tmp/bench.txt
    for r in examples/robots/*.{toml,urdf}; do target/debug/dyngen stats $r; done > /tmp/stats.txt
    python3 docs/bench/summarize.py /tmp/bench.txt /tmp/stats.txt
"""
import json, re, statistics, sys
from pathlib import Path

root = Path(__file__).resolve().parents[2]
bench_txt, stats_txt = Path(sys.argv[1]).read_text(), Path(sys.argv[2]).read_text()

res = {}
for m in re.finditer(r'^(?:Benchmarking )?(\S+/\S+/\S+?):?(?: Analyzing)?\s*\n?\s*time:\s+\[\S+ \S+ (\S+) (\S+)', bench_txt, re.M):
    val, unit = float(m.group(2)), m.group(3)
    res.setdefault(m.group(1), val * 1000 if unit == 'µs' else val)

with open(root / 'docs/bench/dyngen-criterion.txt', 'w') as f:
    f.write("# criterion mean, ns per call; RUSTFLAGS='-C target-cpu=native' cargo bench -p generated\n")
    for k in sorted(res):
        f.write(f"{k}\t{res[k]:.1f}\n")

peers = {}
for line in (root / 'docs/bench/peers.jsonl').read_text().splitlines():
    d = json.loads(line)
    if 'algo' in d:
        peers.setdefault((d['robot'], d['peer'], d['algo']), []).append(d['ns_median'])
P = lambda r, p, a: statistics.median(peers[(r, p, a)])

stats, cur = {}, None
for line in stats_txt.splitlines():
    m = re.match(r'\S+: robot `(\w+)`, (\d+) DOF', line)
    if m:
        cur = m.group(1)
        stats[cur] = {'dof': int(m.group(2))}
        continue
    f = line.split()
    if cur and len(f) == 8 and f[0] != 'function':
        stats[cur][f[0]] = dict(zip(['mul', 'add', 'neg', 'div', 'trig', 'sqrt', 'total'], map(int, f[1:])))

out = []
W = out.append
W("# Performance\n")
W("A draft of the peers table by `docs/bench/summarize.py` (its docstring has the commands), for docs/PERFORMANCE.md, which is kept by hand.\n")
W("## Method\n")
W("- **Machine**: the shared 2-vCPU KVM guest this project runs on (Intel Xeon, family 6 model 167, AVX-512), Debian 12, rustc 1.95.0, gcc 12.2. Measured 2026-12-12.")
W("- **dyngen**: `RUSTFLAGS=\"-C target-cpu=native\" cargo bench -p generated` (criterion 0.8, release profile). Each iteration takes the next of 1000 random states (q in the joint limits, qd ~ U(-2, 2), qdd ~ U(-5, 5), tau ~ U(-10, 10)) and `black_box`es inputs and output. The figure is criterion's mean. The reference interpreter and dynibo 0.5.3 (a runtime Rust dynamics library, same URDFs, same states) run in the same process as baselines.")
W("- **Pinocchio 4.1.0** (header-only C++, `-O3 -march=native -DNDEBUG`) and **its CasADi 3.8.2 generated C** (`gcc -O3 -march=native`): the peer benchmarks in `shared/peers/pinocchio`, 3 interleaved runs of `bench` and `bench_casadi` on ur5 and panda_arm, 1000 states, median over 15 batches per run; the table gives the median of the 3 runs. Raw lines: `docs/bench/peers.jsonl`; dyngen's: `docs/bench/dyngen-criterion.txt`.")
W("- The two benchmarks are separate processes run one after the other on the same idle machine; differences under ~10 % are noise here.")
W("- **What is computed.** dyngen's `mass_matrix` fills the **full** symmetric matrix; Pinocchio's `crba` fills only the upper triangle (CasADi's `crba_full` the full one). dyngen's `inverse_dynamics` includes gravity, rotor inertia and friction (panda_arm has URDF damping 0.003, so a viscous term per joint); Pinocchio's `rnea` includes gravity. `forward_dynamics` is compared with `aba`, `coriolis_matrix` with `computeCoriolisMatrix`, `coriolis_vector` (C qd, no gravity) with dynibo's velocity-product forces.\n")
W("## Against the peers (f64, ns per call)\n")
W("| robot | function | dyngen | Pinocchio | CasADi C | dynibo | vs Pinocchio | vs CasADi | target met |")
W("|---|---|---|---|---|---|---|---|---|")
pairs = [('mass_matrix', 'crba', 'crba_full', 'mass_matrix'), ('coriolis_matrix', 'coriolis', 'coriolis', None),
         ('gravity', 'gravity', 'gravity', 'gravity'), ('inverse_dynamics', 'rnea', 'rnea', 'inverse_dynamics'),
         ('forward_dynamics', 'aba', 'aba', 'forward_dynamics'), ('coriolis_vector', None, None, 'coriolis_vector')]
missed = []
for robot in ['ur5', 'panda_arm']:
    for fn, pa, ca, da in pairs:
        g = res[f'{robot}/{fn}/generated']
        p = P(robot, 'pinocchio-cpp', pa) if pa else None
        c = P(robot, 'casadi-codegen', ca) if ca else None
        d = res.get(f'{robot}/{da}/dynibo') if da else None
        met = '—'
        if p and c:
            if p / g >= 4 and c / g >= 1:
                met = 'yes'
            else:
                met = f'**no**: {p / g:.1f}x vs Pinocchio' if p / g < 4 else '**no**: slower than CasADi'
                missed.append(f'{robot} {fn} ({p / g:.1f}x Pinocchio, {c / g:.2f}x CasADi)')
        fmt = lambda x: f'{x:.0f}' if x else '—'
        W(f"| {robot} | {fn} | {g:.0f} | {fmt(p)} | {fmt(c)} | {fmt(d)} | {f'{p / g:.1f}x' if p else '—'} | {f'{c / g:.2f}x' if c else '—'} | {met} |")
W("")
W("Targets of the generator issue: every function at least 4x faster than the Pinocchio build and no slower than the CasADi-generated code. " +
  ("Missed: " + "; ".join(missed) + ". Pinocchio's `crba` fills half the matrix; dyngen fills all of it." if missed else "All are met.") +
  " The brief's ambition, twice the best generated peer code, is met only where the vs-CasADi column reaches 2x.\n")
W("f32 (same machine): ur5 mass matrix %.0f ns, inverse dynamics %.0f ns; panda_arm %.0f ns and %.0f ns. On x86 f32 saves little; it is there for microcontrollers whose FPU is single precision.\n" % (
    res['ur5/mass_matrix/generated_f32'], res['ur5/inverse_dynamics/generated_f32'], res['panda_arm/mass_matrix/generated_f32'], res['panda_arm/inverse_dynamics/generated_f32']))
W("## Where the time goes\n")
W("- **Trigonometry.** Every function starts with one `libm::sincos` per joint angle it needs, 6.3 ns each on this machine (measured alone, independent calls): about 30 ns of ur5's mass matrix. A hand-written, branching sincos was slower (7.8 ns); the lever left is fewer angles, not faster ones.")
W("- **Operation counts** are below CasADi's instruction counts for the same robots (ur5: CasADi's generated C has 394 instructions for `crba`, 623 for `rnea`, 1348 for `aba`, 3184 for the Coriolis matrix, loads and stores included), because the traced graph folds structural zeros and unit factors and collects constants and like terms, every joint axis is turned to local z, inertias are rotated about z with the double-angle form, and near-permutation placements are exact.\n")
W("## Every bundled robot: generated vs reference interpreter (ns per call, same process)\n")
W("| robot | DOF | function | generated | reference | speed-up | mul | add | neg | div | trig |")
W("|---|---|---|---|---|---|---|---|---|---|---|")
for robot in ['ur5', 'panda_arm', 'puma560', 'arm5_dh', 'tree', 'scara_rrp', 'scara_simple', 'planar_2r']:
    for fn in ['mass_matrix', 'coriolis_matrix', 'coriolis_vector', 'gravity', 'inverse_dynamics', 'forward_dynamics', 'kinetic_energy']:
        g, r, c = res[f'{robot}/{fn}/generated'], res[f'{robot}/{fn}/reference'], stats[robot][fn]
        W(f"| {robot} | {stats[robot]['dof']} | {fn} | {g:.1f} | {r:.0f} | {r / g:.0f}x | {c['mul']} | {c['add']} | {c['neg']} | {c['div']} | {c['trig']} |")
W("\nThe reference interpreter is deliberately plain (nalgebra, heap matrices, exact derivatives of M for C); its numbers show the cost of the obvious way, not a competitor. `potential_energy` is not timed; its counts are in each generated file's header (`dyngen stats PATH` prints them all).\n")
sys.path.insert(0, str(Path(__file__).parent))
import analysis
for line in analysis.section():
    W(line)
W("## Reproducing\n")
W("```bash\nRUSTFLAGS=\"-C target-cpu=native\" cargo bench -p generated > /tmp/bench.txt   # dyngen, reference, dynibo\ncargo run -q -p dyngen --features cli -- stats examples/robots/ur5.urdf            # operation counts\n# peers: ../shared/peers/pinocchio/README.md (setup.sh, make_robots.py, build.sh, build_casadi.sh), then\n#   /tmp/peers-build/pinocchio/bench robots/ur5.pinmodel robots/panda_arm.pinmodel >> docs/bench/peers.jsonl\n#   /tmp/peers-build/pinocchio/bench_casadi robots/ur5.pinmodel robots/panda_arm.pinmodel >> docs/bench/peers.jsonl\npython3 docs/bench/summarize.py /tmp/bench.txt /tmp/stats.txt\nRUSTFLAGS=\"-C target-cpu=native\" cargo bench -p generated --bench analysis > /tmp/analysis.txt\npython3 docs/bench/analysis.py /tmp/analysis.txt\n```\n")
(root / 'docs/bench/summary.md').write_text('\n'.join(out))
print("wrote docs/bench/summary.md;", "missed:", missed or "none")
