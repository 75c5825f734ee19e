"""Brute-force reachability search, independent of the planner (uses only model.py).

A candidate is a template (the pushed end and kind, arc or axial, of each of m <= 6 pushes)
plus continuous arc sweeps summing to the target rotation. For fixed sweeps every pose is
affine in the unknowns u (s per arc, d per axial push), so the closest reachable centre is
a linear programme: minimise |p_end(u) - target|_1 subject to
  push-only & band:  s in [S_MIN, S_MAX] with the sweep's sign;  d in [0.01, 111.76]
  pad:               every pose's centre in [0, 55.88]^2
  jaw:               the pushed end's contact beyond the jaw's edge on its side
                     (x <= -3 for the -x end, x >= 58.88 for the +x end) at the start and
                     end of each of its pushes.
Sweeps: dense random sampling, then Nelder-Mead on the free sweeps from the best samples.
Every solution with residual < TOL is re-checked by model.check_sequence (exact arc/segment
path tests against the full open jaw box and the pad) and by 4000-point sampling.
Restrictions: intermediate |phi| <= PHI_CAP, each |sweep| <= SWEEP_CAP (see report).
"""
import argparse
import json
import sys
import time

import numpy as np
from scipy.optimize import linprog, minimize

from model import (ENDS, S_MIN, S_MAX, MIN_AXIAL, MAX_AXIAL, PAD, JAW_LO, JAW_HI, START,
                   rot, check_sequence, sampled_check, simulate)

SWEEP_CAP = np.radians(60.0)
PHI_CAP = np.radians(50.0)
TOL_P = 0.05           # mm
EPS = 1e-6             # LP safety margin (mm) so boundary solutions pass the strict jaw test
N_LP = 0


def build(template, sweeps, p0=START, phi0=0.0):
    """Affine maps: centre before push k = P[k] + G[k] @ u; also angles."""
    m = len(template)
    P = [np.array(p0, float)]
    G = [np.zeros((2, m))]
    phis = [phi0]
    bounds = []
    it = iter(sweeps)
    kinds = []
    for k, (e, arc) in enumerate(template):
        end = ENDS[e]
        phi = phis[-1]
        R = rot(phi)
        Gk = G[-1].copy()
        if arc:
            a = next(it)
            M = (np.eye(2) - rot(a)) @ R
            Pk = P[-1] + M @ end.L
            Gk[:, k] += M @ end.n
            bounds.append((S_MIN, S_MAX) if a > 0 else (-S_MAX, -S_MIN))
            phis.append(phi + a)
            kinds.append(("arc", a))
        else:
            Pk = P[-1].copy()
            Gk[:, k] += R @ end.t
            bounds.append((MIN_AXIAL, MAX_AXIAL))
            phis.append(phi)
            kinds.append(("axial", 0.0))
        P.append(Pk)
        G.append(Gk)
    return P, G, phis, bounds, kinds


def solve_lp(template, sweeps, target):
    """Min L1 distance of the end centre to target; returns (resid_l1, u) or (inf, None)."""
    global N_LP
    N_LP += 1
    P, G, phis, bounds, kinds = build(template, sweeps)
    m = len(template)
    A_ub, b_ub = [], []
    nv = m + 4

    def row(g):
        r = np.zeros(nv)
        r[:m] = g
        return r
    # pad: 0 <= P + G u <= PAD for every pose
    for k in range(1, m + 1):
        for i in range(2):
            A_ub.append(row(G[k][i])); b_ub.append(PAD - EPS - P[k][i])
            A_ub.append(row(-G[k][i])); b_ub.append(P[k][i] - EPS)
    # jaw: pushed contact beyond its edge at start and end of its push
    for k, (e, _) in enumerate(template):
        c = ENDS[e].contact
        for j in (k, k + 1):
            cx0 = P[j][0] + (rot(phis[j]) @ c)[0]
            if e < 0:   # x <= JAW_LO
                A_ub.append(row(G[j][0])); b_ub.append(JAW_LO - EPS - cx0)
            else:       # x >= JAW_HI
                A_ub.append(row(-G[j][0])); b_ub.append(cx0 - JAW_HI - EPS)
    A_eq = np.zeros((2, nv))
    A_eq[:, :m] = G[m]
    A_eq[0, m:m + 2] = [1, -1]
    A_eq[1, m + 2:m + 4] = [1, -1]
    b_eq = np.asarray(target) - P[m]
    cost = np.zeros(nv)
    cost[m:] = 1.0
    res = linprog(cost, A_ub=np.array(A_ub), b_ub=np.array(b_ub), A_eq=A_eq, b_eq=b_eq,
                  bounds=bounds + [(0, None)] * 4, method="highs")
    if res.status != 0:
        return np.inf, None
    return res.fun, res.x[:m]


def sweeps_ok(sweeps, phi0=0.0):
    if any(abs(a) > SWEEP_CAP or a == 0 for a in sweeps):
        return False
    return all(abs(x) <= PHI_CAP for x in phi0 + np.cumsum(sweeps))


def random_template(rng, m):
    while True:
        t = [(int(rng.choice([-1, 1])), bool(rng.random() > 0.25)) for _ in range(m)]
        if any(a for _, a in t) and not any(
                (not t[i][1]) and (not t[i + 1][1]) and t[i][0] == t[i + 1][0]
                for i in range(m - 1)):
            return t


def random_free(rng, n):
    out = []
    for _ in range(n):
        if rng.random() < 0.5:
            out.append(rng.uniform(-45, 45))
        else:
            out.append(rng.choice([-1, 1]) * 10 ** rng.uniform(np.log10(0.02), np.log10(20)))
    return np.radians(out)


def to_seq(template, sweeps, u):
    it = iter(sweeps)
    seq = []
    for (e, arc), uk in zip(template, u):
        seq.append((e, "arc", next(it), uk) if arc else (e, "axial", 0.0, uk))
    return seq


def verify(template, sweeps, u, target, angle):
    seq = to_seq(template, sweeps, u)
    poses = simulate(seq)
    p, phi = poses[-1]
    err = float(np.linalg.norm(p - target))
    fails = check_sequence(seq)
    samp = sampled_check(seq)
    return seq, err, abs(np.degrees(phi - angle)), fails, samp


def search(target, angle, n_samples, n_refine, rng, max_pushes=6, log=None):
    """Returns dict with the best candidate; stops at the first verified solution."""
    best = []   # (resid, template, free sweeps)
    t0 = time.time()
    n0 = N_LP
    found = None
    per_m = {}
    for m in range(1, max_pushes + 1):
        per_m[m] = np.inf
    for i in range(n_samples):
        m = 1 + i % max_pushes
        tmpl = random_template(rng, m)
        na = sum(a for _, a in tmpl)
        free = random_free(rng, na - 1)
        sweeps = np.append(free, angle - free.sum())
        if not sweeps_ok(sweeps):
            continue
        r, u = solve_lp(tmpl, sweeps, target)
        per_m[m] = min(per_m[m], r)
        if r < np.inf:
            best.append((r, tmpl, free))
        if r < 1e-7:
            seq, err, aerr, fails, samp = verify(tmpl, sweeps, u, target, angle)
            if err < TOL_P and not fails and samp[0]:
                found = (tmpl, sweeps, u, err, aerr, samp)
                break
    best.sort(key=lambda b: b[0])
    refined_best = best[0] if best else None
    if not found:
        seen = 0
        for r0, tmpl, free in best[:n_refine * 5]:
            if seen >= n_refine:
                break
            seen += 1
            if len(free) == 0:
                continue

            def f(x):
                sw = np.append(x, angle - x.sum())
                if not sweeps_ok(sw):
                    return 1e3 + np.sum(np.abs(x))
                return solve_lp(tmpl, sw, target)[0]
            res = minimize(f, free, method="Nelder-Mead",
                           options=dict(maxfev=150 * len(free), xatol=1e-6, fatol=1e-9,
                                        initial_simplex=None))
            if refined_best is None or res.fun < refined_best[0]:
                refined_best = (res.fun, tmpl, res.x)
            if res.fun < 1e-7:
                sw = np.append(res.x, angle - res.x.sum())
                _, u = solve_lp(tmpl, sw, target)
                seq, err, aerr, fails, samp = verify(tmpl, sw, u, target, angle)
                if err < TOL_P and not fails and samp[0]:
                    found = (tmpl, sw, u, err, aerr, samp)
                    break
    out = dict(target=list(map(float, target)), angle_deg=float(np.degrees(angle)),
               lps=N_LP - n0, seconds=round(time.time() - t0, 1),
               best_l1_by_pushes={m: (None if not np.isfinite(v) else round(float(v), 4))
                                  for m, v in per_m.items()})
    if found:
        tmpl, sw, u, err, aerr, samp = found
        out.update(found=True, err_mm=err, err_deg=aerr, sampled=samp[1],
                   sequence=[dict(end=ENDS[e].name, kind=k, sweep_deg=float(np.degrees(a)),
                                  u=float(x)) for e, k, a, x in to_seq(tmpl, sw, u)])
    else:
        out["found"] = False
        if refined_best is not None:
            r, tmpl, free = refined_best
            sw = np.append(free, angle - free.sum())
            rr, u = solve_lp(tmpl, sw, target)
            seq, err, aerr, fails, samp = verify(tmpl, sw, u, target, angle)
            p_end = simulate(seq)[-1][0]
            out.update(closest_l1=float(rr), closest_err_mm=err,
                       closest_end_offset=list(map(float, p_end - START)),
                       closest_checks=fails or "pass",
                       closest_sequence=[dict(end=ENDS[e].name, kind=k,
                                              sweep_deg=float(np.degrees(a)), u=float(x))
                                         for e, k, a, x in seq])
    return out


TARGETS = [
    (10, 2.91, 3.14, -28.00), (18, -3.83, 1.79, -25.99), (21, -4.72, -0.75, -28.41),
    (23, 3.85, 0.41, 24.57), (44, -2.88, 2.42, 28.89), (45, -4.86, -0.96, 28.10),
    (48, -4.00, -0.74, -29.05), (68, -3.59, 2.92, -28.80), (83, 4.32, -1.86, -27.77),
    (90, -3.65, -3.32, 26.15), (102, -3.84, 0.36, -25.96), (165, 3.04, -1.99, 29.04),
    (186, -3.73, -2.84, -29.33),
]

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=6000)
    ap.add_argument("--refine", type=int, default=25)
    ap.add_argument("--max-pushes", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--target", action="append", help="DX,DY,DEG offsets (instead of the 13)")
    ap.add_argument("--out", default="bf_results.json")
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    if a.target:
        items = [(None, *map(float, t.split(","))) for t in a.target]
    else:
        items = TARGETS
    results = []
    for seed, dx, dy, deg in items:
        tgt = START + np.array([dx, dy])
        r = search(tgt, np.radians(deg), a.samples, a.refine, rng, a.max_pushes)
        r["seed"] = seed
        r["offset"] = [dx, dy]
        results.append(r)
        msg = (f"seed {seed} ({dx:+.2f},{dy:+.2f}) {deg:+.2f}: "
               + ("FOUND err %.3g mm, %d pushes" % (r["err_mm"], len(r["sequence"]))
                  if r["found"] else "not found, closest %.3f mm (end offset %s)"
                  % (r.get("closest_err_mm", np.inf),
                     np.round(r.get("closest_end_offset", [np.nan, np.nan]), 3)))
               + f"  [{r['lps']} LPs, {r['seconds']} s]")
        print(msg, flush=True)
        json.dump(results, open(a.out, "w"), indent=1)
