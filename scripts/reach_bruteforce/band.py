"""The reachable band along x at each target angle: the closed-form bound, the brute force's
largest |dx| (same LP as bf.py with objective 'maximise the end centre's x' (or minimise),
any dy), and the project's `reorient reach --nominal` map (read from a JSON file made by
  reorient reach --from 27.94,27.94,0 --angles -30:30:2 --nominal --json > reach_band.json).

Bound (derivation in the report): if the -x end's contact ends inside the jaw's x-range,
the last -x push ended with its contact at x <= -3, and every later push is at the +x end,
whose contact's x changes by exactly 45.50(cos phi_e - cos phi_s) - s (sin phi_e - sin phi_s)
per arc (s sin-difference >= S_MIN |...|) and by -d cos phi per axial push. With
X_- = X_+ - 76.2 cos phi this gives
  dx <= 38.1 cos phi - 30.94 + max_k [ (76.2 - delta)(cos phi_k - cos phi) - S_MIN |sin phi - sin phi_k| ]
maximised at tan phi_k = S_MIN / (76.2 - delta) (14.65 deg) when |phi| exceeds it; mirror for -dx.
"""
import json
import sys

import numpy as np
from scipy.optimize import linprog, minimize

import bf
from model import DELTA, S_MIN, START, ENDS, check_sequence, sampled_check, simulate

K = 76.2 - DELTA
PHI_STAR = np.arctan(S_MIN / K)


def b0(phi):
    return 38.1 * np.cos(phi) - 30.94


def b1(phi):
    a = abs(phi)
    extra = 0.0
    if a > PHI_STAR:
        extra = K * (np.cos(PHI_STAR) - np.cos(a)) - S_MIN * (np.sin(a) - np.sin(PHI_STAR))
    return b0(phi) + extra


def max_dx_lp(template, sweeps, sign):
    """max sign*x_end over u for fixed sweeps (same constraints as bf.solve_lp)."""
    P, G, phis, bounds, kinds = bf.build(template, sweeps)
    m = len(template)
    A_ub, b_ub = [], []
    for k in range(1, m + 1):
        for i in range(2):
            A_ub.append(G[k][i]); b_ub.append(bf.PAD - bf.EPS - P[k][i])
            A_ub.append(-G[k][i]); b_ub.append(P[k][i] - bf.EPS)
    for k, (e, _) in enumerate(template):
        c = ENDS[e].contact
        for j in (k, k + 1):
            cx0 = P[j][0] + (bf.rot(phis[j]) @ c)[0]
            if e < 0:
                A_ub.append(G[j][0]); b_ub.append(bf.JAW_LO - bf.EPS - cx0)
            else:
                A_ub.append(-G[j][0]); b_ub.append(cx0 - bf.JAW_HI - bf.EPS)
    res = linprog(-sign * G[m][0], A_ub=np.array(A_ub), b_ub=np.array(b_ub),
                  bounds=bounds, method="highs")
    if res.status != 0:
        return -np.inf, None
    return sign * (P[m][0] + G[m][0] @ res.x) - sign * START[0], res.x


def brute_band(phi, sign, rng, n=400, refine=6, max_pushes=5):
    best = []
    for i in range(n):
        m = 1 + i % max_pushes
        t = bf.random_template(rng, m)
        na = sum(a for _, a in t)
        free = bf.random_free(rng, na - 1)
        sw = np.append(free, phi - free.sum())
        if not bf.sweeps_ok(sw):
            continue
        v, u = max_dx_lp(t, sw, sign)
        if np.isfinite(v):
            best.append((v, t, free))
    best.sort(key=lambda b: -b[0])
    top = best[0]
    for v0, t, free in best[:refine]:
        if len(free) == 0:
            continue

        def f(x):
            sw = np.append(x, phi - x.sum())
            if not bf.sweeps_ok(sw):
                return 1e3
            return -max_dx_lp(t, sw, sign)[0]
        r = minimize(f, free, method="Nelder-Mead", options=dict(maxfev=100 * len(free)))
        if -r.fun > top[0]:
            top = (-r.fun, t, r.x)
    v, t, free = top
    sw = np.append(free, phi - free.sum())
    _, u = max_dx_lp(t, sw, sign)
    seq = bf.to_seq(t, sw, u)
    ok = not check_sequence(seq) and sampled_check(seq, n=1000)[0]
    return v, ok


if __name__ == "__main__":
    reach = json.load(open(sys.argv[1]))
    rng = np.random.default_rng(7)
    x_min = reach["region"]["x_min"]
    step = reach["region"]["step"]
    y_min = reach["region"]["y_min"]
    # brute force only where asked (CPU): (angle, sign); other entries rely on the model's
    # symmetries (dx,dy,phi)->(dx,-dy,-phi) (mirror) and (dx,dy,phi)->(-dx,-dy,phi) (end swap),
    # checked at +-28 deg.
    jobs = {4: [1], 8: [1], 12: [1], 16: [1], 20: [1], 24: [1], 28: [1, -1], -28: [1], 30: [1]}
    print("angle  B0=38.1cos-30.94  B1(bound)  brute max dx / min dx (paths ok)  map max/min dx  map at dy=0")
    rows = []
    for a in reach["angles"]:
        deg = a["angle_deg"]
        phi = np.radians(deg)
        P = a["pushes"]
        xs = [x_min + step * j - START[0] for i, r in enumerate(P) for j, v in enumerate(r) if v]
        row0 = int(round((START[1] - y_min) / step))
        xs0 = [x_min + step * j - START[0] for j, v in enumerate(P[row0]) if v]
        mp = (max(xs), min(xs)) if xs else (np.nan, np.nan)
        m0 = (max(xs0), min(xs0)) if xs0 else (np.nan, np.nan)
        br = {}
        for sg in jobs.get(int(round(deg)), []) if abs(deg - round(deg)) < 1e-9 else []:
            v, ok = brute_band(phi, sg, rng, n=300, refine=4)
            br[sg] = (sg * v, ok)
        bs = "   ".join(f"{v:+.3f} ({ok})" for v, ok in br.values()) or "-"
        print(f"{deg:6.1f}  {b0(phi):8.3f}  {b1(phi):8.3f}   {bs:32s}  {mp[0]:+5.2f}/{mp[1]:+5.2f}   {m0[0]:+5.2f}/{m0[1]:+5.2f}",
              flush=True)
        rows.append(dict(angle_deg=deg, b0=b0(phi), b1=b1(phi), brute={str(k): v for k, v in br.items()},
                         map_max_dx=mp[0], map_min_dx=mp[1], map_dy0=m0))
    json.dump(rows, open("band_results.json", "w"), indent=1)
