#!/usr/bin/env python3
"""The "Analyses" section of docs/PERFORMANCE.md, from generated/benches/analysis.rs.

    RUSTFLAGS="-C target-cpu=native" cargo bench -p generated --bench analysis > /tmp/analysis.txt
    python3 docs/bench/analysis.py /tmp/analysis.txt

writes the criterion means to docs/bench/analysis-criterion.txt and replaces the section in
docs/PERFORMANCE.md; docs/bench/summarize.py includes the same section when it rebuilds the page.
"""
import re, sys
from pathlib import Path

root = Path(__file__).resolve().parents[2]
data = root / 'docs/bench/analysis-criterion.txt'
UNITS = {'ns': 1e-6, 'µs': 1e-3, 'us': 1e-3, 'ms': 1.0, 's': 1e3}


def parse(text):
    res = {}
    for m in re.finditer(r'^(\S+/\S+?):?\s*\n?\s*time:\s+\[\S+ \S+ (\S+) (\S+)', text, re.M):
        res.setdefault(m.group(1), float(m.group(2)) * UNITS[m.group(3)])
    return res


def section():
    res = {}
    for line in data.read_text().splitlines():
        if line and not line.startswith('#'):
            k, v = line.split('\t')
            res[k] = float(v)
    a_g, a_r = res['analyze_1M_samples_puma560/generated'], res['analyze_1M_samples_puma560/runtime']
    s_g, s_r = res['ctc_10s_1kHz_puma560/generated'], res['ctc_10s_1kHz_puma560/runtime']
    return [
        "## Analyses\n",
        "`generated/benches/analysis.rs`, PUMA 560 (6 DOF), `examples/trajectories/puma560_pick.toml`; criterion means, same process. \"generated\" is the compiled generated code behind `dyngen::analysis::Dynamics`; \"runtime\" is `RuntimeDynamics`, dyngen's algorithms evaluated on f64 without a compile step (what `dyngen analyze` and `dyngen simulate` use).\n",
        "| run | generated | runtime | ratio |",
        "|---|---|---|---|",
        f"| `analyze`, 1,000,000 samples (inverse dynamics, peaks, RMS, power, energy) | {a_g:.0f} ms ({a_g:.0f} ns per sample) | {a_r:.0f} ms | {a_r / a_g:.1f}x |",
        f"| computed-torque simulation, 10 s at 1 kHz (RK4: 4 inverse + 4 forward dynamics per step) | {s_g:.2f} ms ({s_g * 100:.0f} ns per step, {10e3 / s_g:.0f}x real time) | {s_r:.1f} ms | {s_r / s_g:.1f}x |",
        "",
        "Per sample, the analysis costs more than one generated inverse dynamics call (110 ns for the PUMA 560, table above) because it also evaluates the six trajectory laws (each a segment search and a polynomial, or a sine) and updates the peak records; the CTC step adds four trajectory evaluations and the RK4 bookkeeping to its eight dynamics calls (about 970 ns). The CLI also writes every sample to CSV, which dominates its wall time.\n",
    ]


def splice(page, lines):
    text = page.read_text()
    block = '\n'.join(lines) + '\n'
    if '## Analyses' in text:
        text = re.sub(r'## Analyses\n.*?(?=## Reproducing)', lambda _: block, text, flags=re.S)
    else:
        text = text.replace('## Reproducing', block + '## Reproducing')
    page.write_text(text)


if __name__ == '__main__':
    res = parse(Path(sys.argv[1]).read_text())
    with open(data, 'w') as f:
        f.write("# criterion mean, ms per run; RUSTFLAGS='-C target-cpu=native' cargo bench -p generated --bench analysis\n")
        for k in sorted(res):
            f.write(f"{k}\t{res[k]:.3f}\n")
    splice(root / 'docs/PERFORMANCE.md', section())
    print("wrote", data, "and the Analyses section of docs/PERFORMANCE.md")
