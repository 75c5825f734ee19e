"""Cross-check model.py against plans printed by
  reorient plan --from 27.94,27.94,0 --to X,Y,A --strategy multi-push --band 2:80 --json
Each step's printed rotation centre is converted to this model's locus offset s (and the
printed axial offset to d); the model's forward simulation from the start must land on each
printed step end pose within 0.01 mm / 0.01 deg, the centre must lie on this model's locus
line (within 1e-6 mm), and |pushing angle| must equal atan(delta/|s|) within 1e-6 deg.
Usage: python check_plans.py plan_*.json"""
import json
import sys

import numpy as np

from model import ENDS, DELTA, START, rot, simulate, check_sequence, sampled_check

worst = 0.0
ok_all = True
for fn in sys.argv[1:]:
    d = json.load(open(fn))
    if "multi_push" not in d:
        print(fn, "not a reachable plan, skipped")
        continue
    ends = [-1 if s["end"] == "minus" else 1 for s in d["multi_push"]["steps"]]
    steps = d["plans"][0]["steps"]
    p, phi = START.copy(), 0.0
    seq = []
    for e, st in zip(ends, steps):
        end = ENDS[e]
        if st["kind"] == "arc":
            sweep = np.radians(st["sweep_deg"])
            q = rot(-phi) @ (np.array(st["centre"]) - p)
            off_line = (q - end.L) @ end.t
            s = (q - end.L) @ end.n
            theta = np.degrees(np.arctan(DELTA / abs(s)))
            dtheta = abs(theta - abs(st["pushing_angle_deg"]))
            assert abs(off_line) < 1e-6, (fn, off_line)
            assert dtheta < 1e-6, (fn, theta, st["pushing_angle_deg"])
            seq.append((e, "arc", sweep, s))
        else:
            off = np.array(st["offset"])
            dvec = rot(phi) @ end.t
            dd = off @ dvec
            assert np.linalg.norm(off - dd * dvec) < 1e-6, (fn, off, dvec)
            seq.append((e, "axial", 0.0, dd))
        poses = simulate(seq)
        p, phi = poses[-1]
        pe = np.array([st["end"]["x"], st["end"]["y"]])
        err_p = np.linalg.norm(p - pe)
        err_a = abs(np.degrees(phi) - st["end"]["angle_deg"])
        worst = max(worst, err_p)
        if err_p > 0.01 or err_a > 0.01:
            ok_all = False
        print(f"  {fn} step {len(seq)} {end.name} {seq[-1][1]} "
              f"sweep={np.degrees(seq[-1][2]):+.3f} u={seq[-1][3]:+.4f}  "
              f"|dp|={err_p:.2e} mm |da|={err_a:.2e} deg")
    fails = check_sequence(seq)
    samp = sampled_check(seq)
    print(fn, "exact checks:", fails or "pass", "| sampled:", samp)
    ok_all &= not fails and samp[0]
print("ALL OK" if ok_all else "MISMATCH", f"worst position error {worst:.2e} mm")
