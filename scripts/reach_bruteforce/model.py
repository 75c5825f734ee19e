"""Independent re-implementation of the multi-push kinematic model (straight-line locus,
push geometry fixed in the peg frame at the start pose) and its path checks.

Numbers from the project's binary (not re-derived):
  reorient locus --shape rect:55.88,6.35 --contact -10.16,3.175 --angles 2:80:0.5 --band 2:80
  reorient locus --shape rect:55.88,6.35 --contact 66.04,3.175 --angles 2:80:0.5 --band 2:80
  -> delta = 45.50477632880958 mm, b = 38.1 mm, pure translation line 0 deg (-x end), 180 deg (+x end)
The footprint on the pad at the start pose is the peg clipped to the pad, a 55.88 x 6.35
rectangle centred on the peg's centre (peg.rs push_geometry_of: uniform pressure on the footprint,
contact at the middle of the end, band 2..80 deg, 0.5 deg steps). `plan --band 2:80 --json` prints
the same delta under "geometry".
Units: mm, rad internally.
"""
import numpy as np

DELTA = 45.50477632880958
HALF_L = 38.1
PAD = 55.88
MARGIN = 3.0
JAW_LO, JAW_HI = -MARGIN, PAD + MARGIN
BAND = (np.radians(2.0), np.radians(80.0))
S_MIN = DELTA / np.tan(BAND[1])   # |s| range from |theta| = atan(delta/|s|) in the band
S_MAX = DELTA / np.tan(BAND[0])
MIN_AXIAL = 0.01
MAX_AXIAL = 2 * PAD
START = np.array([27.94, 27.94])


def rot(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s], [s, c]])


def perp(v):
    return np.array([-v[1], v[0]])


class End:
    def __init__(self, sign):
        self.sign = sign                      # -1: -x end, +1: +x end
        self.contact = np.array([sign * HALF_L, 0.0])
        self.t = np.array([-sign * 1.0, 0.0])  # pure translation line (toward the CoP)
        self.n = perp(self.t)                  # locus direction
        self.L = self.contact + DELTA * self.t  # locus centre
        self.name = "-x" if sign < 0 else "+x"


MINUS, PLUS = End(-1), End(+1)
ENDS = {-1: MINUS, 1: PLUS}


def push_step(p, phi, end, kind, sweep, u):
    """One push from centre p, angle phi. kind 'arc' (u = s) or 'axial' (u = d).
    Returns (p_new, phi_new, rotation centre or None)."""
    if kind == "arc":
        q = end.L + u * end.n
        c = p + rot(phi) @ q
        p_new = p + (np.eye(2) - rot(sweep)) @ rot(phi) @ q
        return p_new, phi + sweep, c
    return p + u * (rot(phi) @ end.t), phi, None


def simulate(seq, p0=START, phi0=0.0):
    """seq: list of (end_sign, kind, sweep, u). Returns list of (p, phi) poses."""
    poses = [(np.array(p0, float), phi0)]
    for e, kind, sweep, u in seq:
        p, phi = poses[-1]
        p2, phi2, _ = push_step(p, phi, ENDS[e], kind, sweep, u)
        poses.append((p2, phi2))
    return poses


# ---------- exact path checks (written independently of swept.rs) ----------

def _on_open_arc(ang, a0, sweep, eps=1e-12):
    d = (ang - a0) % (2 * np.pi) if sweep >= 0 else (a0 - ang) % (2 * np.pi)
    return eps < d < abs(sweep) - eps


def arc_extent(c, p0, sweep):
    rel = p0 - c
    r = np.hypot(*rel)
    a0 = np.arctan2(rel[1], rel[0])
    p1 = c + rot(sweep) @ rel
    pts = [p0, p1]
    for k in range(4):
        ang = k * np.pi / 2
        if _on_open_arc(ang, a0, sweep):
            pts.append(c + r * np.array([np.cos(ang), np.sin(ang)]))
    pts = np.array(pts)
    return pts.min(0), pts.max(0)


def strictly_in_jaw(x):
    return JAW_LO < x[0] < JAW_HI and JAW_LO < x[1] < JAW_HI


def in_pad(x, tol=0.0):
    return -tol <= x[0] <= PAD + tol and -tol <= x[1] <= PAD + tol


def arc_avoids_jaw(c, p0, sweep):
    rel = p0 - c
    p1 = c + rot(sweep) @ rel
    if strictly_in_jaw(p0) or strictly_in_jaw(p1):
        return False
    r2 = rel @ rel
    a0 = np.arctan2(rel[1], rel[0])
    for axis in (0, 1):
        for val in (JAW_LO, JAW_HI):
            off = val - c[axis]
            disc = r2 - off * off
            if disc <= 0:
                continue
            other = 1 - axis
            for sgn in (-1, 1):
                w = c[other] + sgn * np.sqrt(disc)
                if not (JAW_LO < w < JAW_HI):
                    continue
                v = np.zeros(2)
                v[axis] = off
                v[other] = w - c[other]
                if _on_open_arc(np.arctan2(v[1], v[0]), a0, sweep):
                    return False
    return True


def segment_avoids_jaw(p0, off):
    t0, t1 = 0.0, 1.0
    for i in range(2):
        x, d = p0[i], off[i]
        if d == 0.0:
            if x <= JAW_LO or x >= JAW_HI:
                return True
            continue
        a, b = (JAW_LO - x) / d, (JAW_HI - x) / d
        t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
    return not (t0 < t1)


def check_sequence(seq, p0=START, phi0=0.0, tol=1e-9):
    """Exact checks of every push: push-only and band (from s and sweep), axial length,
    centre on the pad and pushed contact out of the open jaw box along the whole path.
    Returns list of failure strings (empty: ok)."""
    fails = []
    p, phi = np.array(p0, float), phi0
    for k, (e, kind, sweep, u) in enumerate(seq):
        end = ENDS[e]
        contact0 = p + rot(phi) @ end.contact
        p2, phi2, c = push_step(p, phi, end, kind, sweep, u)
        if kind == "arc":
            if sweep == 0 or np.sign(u) != np.sign(sweep):
                fails.append(f"step {k}: pull (s={u:.3f}, sweep={sweep:.4f})")
            if not (S_MIN - tol <= abs(u) <= S_MAX + tol):
                fails.append(f"step {k}: |s|={abs(u):.3f} outside band [{S_MIN:.3f},{S_MAX:.1f}]")
            lo, hi = arc_extent(c, p, sweep)
            if not (in_pad(lo, tol) and in_pad(hi, tol)):
                fails.append(f"step {k}: centre leaves pad")
            if not arc_avoids_jaw(c, contact0, sweep):
                fails.append(f"step {k}: contact enters jaw")
        else:
            if not (MIN_AXIAL - tol <= u <= MAX_AXIAL):
                fails.append(f"step {k}: axial d={u:.4f} out of range")
            off = p2 - p
            if not (in_pad(p, tol) and in_pad(p2, tol)):
                fails.append(f"step {k}: centre leaves pad")
            if not segment_avoids_jaw(contact0, off):
                fails.append(f"step {k}: contact enters jaw")
        p, phi = p2, phi2
    return fails


def sampled_check(seq, p0=START, phi0=0.0, n=4000, tol=1e-7):
    """Dense-sampling cross-check of the path conditions (independent of the exact one)."""
    p, phi = np.array(p0, float), phi0
    worst_jaw = np.inf   # smallest distance outside the jaw's nearest edge (>=0 ok)
    for e, kind, sweep, u in seq:
        end = ENDS[e]
        for f in np.linspace(0, 1, n):
            if kind == "arc":
                q, _, _ = push_step(p, phi, end, "arc", sweep * f, u)
                ph = phi + sweep * f
            else:
                q, ph, _ = push_step(p, phi, end, "axial", 0.0, u * f)
            cpt = q + rot(ph) @ end.contact
            if not in_pad(q, tol):
                return False, "centre off pad"
            out = max(JAW_LO - cpt[0], cpt[0] - JAW_HI, JAW_LO - cpt[1], cpt[1] - JAW_HI)
            worst_jaw = min(worst_jaw, out)
            if out < -tol:
                return False, f"contact in jaw by {-out:.2e}"
        p, phi, _ = push_step(p, phi, end, kind, sweep, u)
    return True, f"min clearance {worst_jaw:.4f}"
