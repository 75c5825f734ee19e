"""Summarise bf.py's results: for each found sequence, also a simplified one (consecutive arcs
at the same end about the same peg-frame centre merged, axial pushes of the 0.01 mm minimum
dropped), re-simulated and re-checked (exact path tests + 4000-point sampling); it is kept
only if it still ends within 0.05 mm / 0.05 deg and passes.
Usage: python report.py bf_nominal.json"""
import json
import sys

import numpy as np

from model import START, check_sequence, sampled_check, simulate

E = {"-x": -1, "+x": 1}


def simplify(seq):
    out = []
    for e, k, a, u in seq:
        if k == "axial" and u <= 0.0100001:
            continue
        if out and k == "arc" and out[-1][1] == "arc" and out[-1][0] == e and abs(out[-1][3] - u) < 1e-9:
            pe, pk, pa, pu = out.pop()
            out.append((e, k, pa + a, u))
            continue
        out.append((e, k, a, u))
    return out


def fmt(seq):
    return "; ".join(f"{'+x' if e > 0 else '-x'} " + (f"arc {np.degrees(a):+.2f}deg s={u:+.2f}"
                     if k == "arc" else f"axial d={u:.2f}") for e, k, a, u in seq)


for r in json.load(open(sys.argv[1])):
    tgt = np.array(r["target"])
    ang = np.radians(r["angle_deg"])
    head = f"seed {r['seed']} ({r['offset'][0]:+.2f},{r['offset'][1]:+.2f}) {r['angle_deg']:+.2f}deg"
    if r["found"]:
        seq = [(E[s["end"]], s["kind"], np.radians(s["sweep_deg"]), s["u"]) for s in r["sequence"]]
        simp = simplify(seq)
        p, phi = simulate(simp)[-1]
        err, aerr = np.linalg.norm(p - tgt), abs(np.degrees(phi - ang))
        fails, samp = check_sequence(simp), sampled_check(simp)
        use = simp if (err < 0.05 and aerr < 0.05 and not fails and samp[0]) else seq
        p, phi = simulate(use)[-1]
        print(f"{head}: FOUND, {len(use)} pushes, end error {np.linalg.norm(p - tgt):.3f} mm "
              f"{abs(np.degrees(phi - ang)):.1e} deg, exact checks {check_sequence(use) or 'pass'}, "
              f"sampled {sampled_check(use)[1]}  [{r['lps']} LPs]\n    {fmt(use)}")
    else:
        print(f"{head}: not found; closest end offset ({r['closest_end_offset'][0]:+.3f},"
              f"{r['closest_end_offset'][1]:+.3f}) at the target angle, {r['closest_err_mm']:.3f} mm "
              f"away (checks {r['closest_checks']})  [{r['lps']} LPs, {r['seconds']} s]; "
              f"best L1 by pushes {r['best_l1_by_pushes']}")
