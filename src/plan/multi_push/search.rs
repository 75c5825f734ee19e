//! The search of the multi-push planner: sequences of pushes with their sweeps fixed,
//! solved exactly for the centres' locus offsets and the axial push lengths.
//!
//! A push at end e turning by α about the peg-frame point q = L_e + s n_e (L_e the locus
//! centre, n_e the locus direction, s the offset along the locus line) moves the peg's
//! centre p by (I − R(α)) R(φ) q, where φ is the orientation before the push: the point
//! q stays where it is while the body turns about it. An axial push by d moves it by
//! d R(φ) t_e (t_e the pure translation line). The orientations are fixed by the sweeps,
//! so the final centre is affine in the unknowns u = (s or d per push):
//!
//! ```text
//! p_end = p_start + Σ_k M_k c_k + Σ_k u_k a_k,   a_k = M_k d_k,
//! M_k = (I − R(α_k)) R(φ_{k−1}), c_k = L_e, d_k = n_e   (arc)
//! M_k = R(φ_{k−1}),              c_k = 0,   d_k = t_e   (axial)
//! ```
//!
//! and reaching the target is two linear equations: one push (m = 1) must be consistent,
//! two (m = 2) have one solution, three (m = 3) a line of solutions u₀ + t v (v the null
//! vector), on which each unknown's interval (the band's |s| range on the side the sweep's
//! sense needs, since a push never pulls; d ≥ 0) cuts an interval of t. The sweeps are
//! searched on grids, their sum fixed to the target's rotation.

use nalgebra::{Matrix2, Vector3};

use super::swept;
use crate::geometry::Pose;
use crate::geometry::{Vec2, rotation};
use crate::mechanics::PushGeometry;
use crate::plan::Workspace;
use crate::world::peg::PegEnd;

/// Most pushes in one plan.
pub const MAX_PUSHES: usize = 3;

/// The shortest axial push (mm) that counts as a push.
pub const MIN_AXIAL: f64 = 0.01;

/// What a push does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PushKind {
    /// A turn by `sweep` (rad) about a centre on the pushed end's locus line.
    Arc { sweep: f64 },
    /// A push along the pushed end's pure translation line.
    Axial,
}

/// One push of a sequence, its unknown (s or d) not yet chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushSpec {
    pub end: PegEnd,
    pub kind: PushKind,
}

/// An end the planner may push: its geometry and the |s| range its band allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndModel {
    pub end: PegEnd,
    pub geometry: PushGeometry,
    /// |s| ∈ [s_min, s_max]: |θ| = atan(δ/|s|) inside the band.
    pub s_min: f64,
    pub s_max: f64,
}

impl EndModel {
    pub fn new(end: PegEnd, geometry: PushGeometry, band: (f64, f64)) -> Self {
        let d = geometry.delta;
        let s_max = if band.0 > 0.0 {
            d / band.0.tan()
        } else {
            1e4 * d
        };
        Self {
            end,
            geometry,
            s_min: d / band.1.tan(),
            s_max,
        }
    }
}

/// The limits the search checks, each step along its whole path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchLimits {
    /// Where the peg's centre must stay (closed box).
    pub workspace: Option<Workspace>,
    /// Where the pushed contact must never be (open box).
    pub keep_out: Option<Workspace>,
    /// The longest axial push considered (mm).
    pub max_axial: f64,
}

/// A sequence of pushes with fixed sweeps: the affine map from the unknowns to the end
/// position, and the unknowns' intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    pub pushes: [PushSpec; MAX_PUSHES],
    pub n: usize,
    /// Orientation before each push and at the end.
    pub angles: [f64; MAX_PUSHES + 1],
    /// M_k c_k and a_k of each push.
    pub base: [Vec2; MAX_PUSHES],
    pub a: [Vec2; MAX_PUSHES],
    /// Each unknown's interval.
    pub interval: [(f64, f64); MAX_PUSHES],
    /// p_start + Σ M_k c_k.
    pub offset: Vec2,
    /// The geometry of each push's end.
    pub geometry: [PushGeometry; MAX_PUSHES],
    /// Each push's contact turned into the pad frame's orientation before and after the
    /// push (R(φ_k)·c, R(φ_{k+1})·c): the orientations are fixed by the sweeps, so the
    /// path checks need no trigonometry per candidate.
    contact_turned: [(Vec2, Vec2); MAX_PUSHES],
    /// R(φ_k)·L_e and R(φ_k)·n_e of each push: its turn's centre offset from the peg's
    /// centre is their combination with s.
    centre_turned: [(Vec2, Vec2); MAX_PUSHES],
    /// The bounding box (min, max) of every end centre the unknowns' intervals give:
    /// offset + Σ a_k [lo_k, hi_k].
    image: (Vec2, Vec2),
    solver: Solver,
}

#[derive(Debug, Clone, PartialEq)]
enum Solver {
    One,
    Two(Matrix2<f64>),
    /// The pseudo-inverse's rows (u₀ = P r) and the null vector.
    Three([Vec2; 3], Vector3<f64>),
}

impl Linear {
    /// The map for `pushes` from `start`, or `None` if an end has no model or the system
    /// is singular.
    pub fn new(
        start: &Pose,
        pushes: &[PushSpec],
        models: &[EndModel],
        limits: &SearchLimits,
    ) -> Option<Self> {
        let n = pushes.len();
        if n == 0 || n > MAX_PUSHES {
            return None;
        }
        let mut specs = [pushes[0]; MAX_PUSHES];
        let mut angles = [start.angle; MAX_PUSHES + 1];
        let mut base = [Vec2::zeros(); MAX_PUSHES];
        let mut a = [Vec2::zeros(); MAX_PUSHES];
        let mut interval = [(0.0, 0.0); MAX_PUSHES];
        let mut geometry = [models.first()?.geometry; MAX_PUSHES];
        let mut contact_turned = [(Vec2::zeros(), Vec2::zeros()); MAX_PUSHES];
        let mut centre_turned = [(Vec2::zeros(), Vec2::zeros()); MAX_PUSHES];
        let mut offset = start.position;
        for (k, push) in pushes.iter().enumerate() {
            specs[k] = *push;
            let model = models.iter().find(|m| m.end == push.end)?;
            let g = model.geometry;
            geometry[k] = g;
            let phi = angles[k];
            let r_phi = rotation(phi);
            centre_turned[k] = (r_phi * g.locus_centre(), r_phi * g.locus_direction());
            match push.kind {
                PushKind::Arc { sweep } => {
                    let m = (Matrix2::identity() - rotation(sweep)) * r_phi;
                    base[k] = m * g.locus_centre();
                    a[k] = m * g.locus_direction();
                    interval[k] = if sweep > 0.0 {
                        (model.s_min, model.s_max)
                    } else {
                        (-model.s_max, -model.s_min)
                    };
                    angles[k + 1] = phi + sweep;
                }
                PushKind::Axial => {
                    base[k] = Vec2::zeros();
                    a[k] = r_phi * g.ptl();
                    interval[k] = (MIN_AXIAL, limits.max_axial);
                    angles[k + 1] = phi;
                }
            }
            offset += base[k];
            contact_turned[k] = (r_phi * g.contact, rotation(angles[k + 1]) * g.contact);
        }
        // The screen's box: the first unknown only over the part of its interval whose
        // first push ends where `path_ok`'s first test lets it (an empty part: no target
        // is reachable by this sequence, and the screen passes none).
        let first = first_push_passes(
            start.position + base[0],
            a[0],
            interval[0],
            contact_turned[0].1,
            limits,
        );
        let (mut lo, mut hi) = (offset, offset);
        for k in 0..n {
            let (u0, u1) = if k == 0 {
                first.unwrap_or((f64::INFINITY, f64::NEG_INFINITY))
            } else {
                interval[k]
            };
            let (e0, e1) = (a[k] * u0, a[k] * u1);
            lo += e0.inf(&e1);
            hi += e0.sup(&e1);
        }
        if first.is_none() {
            (lo, hi) = (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY));
        }
        let last = angles[n];
        for angle in angles.iter_mut().skip(n + 1) {
            *angle = last;
        }
        let scale = a[..n].iter().map(|v| v.norm()).fold(0.0, f64::max);
        if scale == 0.0 {
            return None;
        }
        let solver = match n {
            1 => Solver::One,
            2 => {
                let m = Matrix2::from_columns(&[a[0], a[1]]);
                if m.determinant().abs() <= 1e-12 * scale * scale {
                    return None;
                }
                Solver::Two(m.try_inverse()?)
            }
            _ => {
                let row = |i: usize| Vector3::new(a[0][i], a[1][i], a[2][i]);
                let (r0, r1) = (row(0), row(1));
                let null = r0.cross(&r1);
                if null.norm() <= 1e-12 * scale * scale {
                    return None;
                }
                // P = Aᵀ (A Aᵀ)⁻¹.
                let gram = Matrix2::new(r0.dot(&r0), r0.dot(&r1), r1.dot(&r0), r1.dot(&r1));
                let gi = gram.try_inverse()?;
                let mut rows = [Vec2::zeros(); 3];
                for (k, row) in rows.iter_mut().enumerate() {
                    let at = Vec2::new(a[k][0], a[k][1]);
                    *row = gi.transpose() * at;
                }
                Solver::Three(rows, null.normalize())
            }
        };
        Some(Self {
            pushes: specs,
            n,
            angles,
            base,
            a,
            interval,
            offset,
            geometry,
            contact_turned,
            centre_turned,
            image: (lo, hi),
            solver,
        })
    }

    /// Whether the first push may start at `start`: its contact outside `keep_out` (the
    /// first of [`Linear::path_ok`]'s checks that depends on the sequence alone).
    pub fn starts_clear(&self, start: Vec2, keep_out: Option<&Workspace>) -> bool {
        keep_out.is_none_or(|j| !j.contains_strictly(start + self.contact_turned[0].0))
    }

    /// The screen of whether a target may be reached at all (see [`ReachScreen`]).
    pub fn screen(&self) -> ReachScreen {
        ReachScreen {
            image: self.image,
            last_contact: self.contact_turned[self.n - 1].1,
        }
    }

    /// The number of pushes.
    pub fn pushes_count(&self) -> usize {
        self.n
    }

    /// The push path of the contact for unknown `u` of push `k` (mm): R|α| for an arc,
    /// R = √(δ² + s²) the contact's distance from the centre; d for an axial push.
    pub fn push_length(&self, k: usize, u: f64) -> f64 {
        match self.pushes[k].kind {
            PushKind::Arc { sweep } => {
                let d = self.geometry[k].delta;
                sweep.abs() * (d * d + u * u).sqrt()
            }
            PushKind::Axial => u,
        }
    }

    fn total_length(&self, u: &[f64; MAX_PUSHES]) -> f64 {
        (0..self.n).map(|k| self.push_length(k, u[k])).sum()
    }

    fn in_intervals(&self, u: &[f64; MAX_PUSHES]) -> bool {
        (0..self.n).all(|k| u[k] >= self.interval[k].0 && u[k] <= self.interval[k].1)
    }

    /// The unknowns that put the peg's centre at `target` with every unknown inside its
    /// interval: none, one, or (three pushes) samples along the line of solutions — the
    /// least push length on it and fixed fractions of the feasible stretch, so that a path
    /// check that fails at one has others to try.
    /// `optimum`: include the least-length sample (the planner does; the reachability map,
    /// which needs only one feasible solution, skips its cost).
    pub fn solutions(&self, target: Vec2, optimum: bool, out: &mut Vec<[f64; MAX_PUSHES]>) {
        out.clear();
        let r = target - self.offset;
        match &self.solver {
            Solver::One => {
                let a = self.a[0];
                let u = r.dot(&a) / a.norm_squared();
                let residual = (r - a * u).norm();
                let uu = [u, 0.0, 0.0];
                if residual <= 1e-9 * (1.0 + r.norm()) && self.in_intervals(&uu) {
                    out.push(uu);
                }
            }
            Solver::Two(inv) => {
                let u = inv * r;
                let uu = [u.x, u.y, 0.0];
                if self.in_intervals(&uu) {
                    out.push(uu);
                }
            }
            Solver::Three(rows, v) => {
                let u0 = [rows[0].dot(&r), rows[1].dot(&r), rows[2].dot(&r)];
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                for k in 0..3 {
                    let (a, b) = self.interval[k];
                    if v[k].abs() < 1e-15 {
                        if u0[k] < a || u0[k] > b {
                            return;
                        }
                        continue;
                    }
                    let (ta, tb) = ((a - u0[k]) / v[k], (b - u0[k]) / v[k]);
                    lo = lo.max(ta.min(tb));
                    hi = hi.min(ta.max(tb));
                }
                if lo > hi || lo.is_nan() || !lo.is_finite() || !hi.is_finite() {
                    return;
                }
                let at = |t: f64| [u0[0] + t * v[0], u0[1] + t * v[1], u0[2] + t * v[2]];
                if optimum {
                    // Push length is convex in t (a sum of |α|·√(δ² + s²) and d): golden
                    // section.
                    let phi = 0.5 * (5f64.sqrt() - 1.0);
                    let (mut a, mut b) = (lo, hi);
                    for _ in 0..48 {
                        let c = b - phi * (b - a);
                        let d = a + phi * (b - a);
                        if self.total_length(&at(c)) <= self.total_length(&at(d)) {
                            b = d;
                        } else {
                            a = c;
                        }
                    }
                    out.push(at(0.5 * (a + b)));
                }
                for f in [0.02, 0.25, 0.5, 0.75, 0.98] {
                    out.push(at(lo + f * (hi - lo)));
                }
                out.retain(|u| self.in_intervals(u));
            }
        }
    }

    /// The poses before each push and at the end for unknowns `u` (the affine formula).
    pub fn poses(&self, start: &Pose, u: &[f64; MAX_PUSHES]) -> [Pose; MAX_PUSHES + 1] {
        let mut poses = [*start; MAX_PUSHES + 1];
        for k in 0..self.n {
            let p = poses[k].position + self.base[k] + self.a[k] * u[k];
            poses[k + 1] = Pose {
                position: p,
                angle: self.angles[k + 1],
            };
        }
        for k in self.n + 1..=MAX_PUSHES {
            poses[k] = poses[self.n];
        }
        poses
    }

    /// The centre of push `k`'s turn from `pose` (world), for an arc.
    pub fn centre(&self, k: usize, pose: &Pose, s: f64) -> Vec2 {
        let g = &self.geometry[k];
        pose.to_world(g.locus_centre() + g.locus_direction() * s)
    }

    /// The peg's centre before each push and at the end for unknowns `u` (the affine
    /// formula, as [`Linear::poses`] without the orientations).
    fn positions(&self, start: Vec2, u: &[f64; MAX_PUSHES]) -> [Vec2; MAX_PUSHES + 1] {
        let mut p = [start; MAX_PUSHES + 1];
        for k in 0..self.n {
            p[k + 1] = p[k] + self.base[k] + self.a[k] * u[k];
        }
        p
    }

    /// Whether every push keeps the centre in the workspace and the pushed contact out of
    /// the keep-out box along its whole path: the ends of each step first (cheap), then
    /// the exact swept tests. The turned contacts and locus vectors are the ones
    /// [`Linear::new`] made, so the checks are the same as on [`Linear::poses`].
    pub fn path_ok(&self, start: &Pose, u: &[f64; MAX_PUSHES], limits: &SearchLimits) -> bool {
        let p = self.positions(start.position, u);
        for k in 0..self.n {
            let (from, to) = (p[k], p[k + 1]);
            let (c_from, c_to) = self.contact_turned[k];
            if let Some(w) = &limits.workspace
                && !(w.contains(from) && w.contains(to))
            {
                return false;
            }
            if let Some(j) = &limits.keep_out
                && (j.contains_strictly(from + c_from) || j.contains_strictly(to + c_to))
            {
                return false;
            }
        }
        for k in 0..self.n {
            let (from, to) = (p[k], p[k + 1]);
            let (c_from, c_to) = self.contact_turned[k];
            let ok = match self.pushes[k].kind {
                PushKind::Arc { sweep } => {
                    let (l, n) = self.centre_turned[k];
                    let c = from + l + n * u[k];
                    limits
                        .workspace
                        .is_none_or(|w| swept::arc_inside_to(c, from, to, sweep, &w))
                        && limits.keep_out.is_none_or(|j| {
                            swept::arc_avoids_to(c, from + c_from, to + c_to, sweep, &j)
                        })
                }
                PushKind::Axial => {
                    let offset = self.a[k] * u[k];
                    limits
                        .workspace
                        .is_none_or(|w| swept::segment_inside(from, offset, &w))
                        && limits
                            .keep_out
                            .is_none_or(|j| swept::segment_avoids(from + c_from, offset, &j))
                }
            };
            if !ok {
                return false;
            }
        }
        true
    }
}

/// The part of the first unknown's interval `[lo, hi]` (widened by a rounding slack,
/// so that it never drops a value the exact test keeps) over which the first push's end
/// `centre + a·u` is in the workspace and its contact there, `+ contact`, is not strictly
/// inside the keep-out box — the first of [`Linear::path_ok`]'s tests that depends on the
/// unknown. Each test is a box, so along the line it keeps (workspace) or removes
/// (keep-out) one interval of u; a removed interval inside `[lo, hi]` would leave two
/// parts, and then the whole interval is kept (the screen stays a superset). `None` when
/// no value passes.
fn first_push_passes(
    centre: Vec2,
    a: Vec2,
    (lo, hi): (f64, f64),
    contact: Vec2,
    limits: &SearchLimits,
) -> Option<(f64, f64)> {
    let slack = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
    // The u for which `from + a·u` lies in [min, max] on both axes (closed), as an
    // interval, or `None` if no u does.
    let inside = |from: Vec2, b: &Workspace| -> Option<(f64, f64)> {
        let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
        for i in 0..2 {
            if a[i] == 0.0 {
                if from[i] < b.min[i] || from[i] > b.max[i] {
                    return None;
                }
                continue;
            }
            let (x, y) = ((b.min[i] - from[i]) / a[i], (b.max[i] - from[i]) / a[i]);
            t0 = t0.max(x.min(y));
            t1 = t1.min(x.max(y));
        }
        (t0 <= t1).then_some((t0, t1))
    };
    let (mut lo, mut hi) = (lo, hi);
    if let Some(w) = &limits.workspace {
        let (t0, t1) = inside(centre, w)?;
        lo = lo.max(t0 - slack);
        hi = hi.min(t1 + slack);
        if lo > hi {
            return None;
        }
    }
    if let Some(j) = &limits.keep_out
        && let Some((t0, t1)) = inside(centre + contact, j)
    {
        // Strictly inside for u in (t0, t1); kept with the slack on both sides.
        let (t0, t1) = (t0 + slack, t1 - slack);
        if t0 <= lo && t1 >= hi {
            return None;
        } else if t0 <= lo && t1 > lo {
            lo = t1;
        } else if t1 >= hi && t0 < hi {
            hi = t0;
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The cheapest part of [`Linear::path_ok`], judged once per target before any solving,
/// kept apart from the sequence (a few words, so a map's scan over thousands of them stays
/// in cache): the box of every end centre the unknowns' intervals give, and the last
/// push's contact relative to the peg's centre at the end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachScreen {
    image: (Vec2, Vec2),
    last_contact: Vec2,
}

impl ReachScreen {
    /// Whether `target` is inside the box (with a rounding slack) with the last push's
    /// contact there outside `keep_out`.
    pub fn may_reach(&self, target: Vec2, keep_out: Option<&Workspace>) -> bool {
        let slack = 1e-9 * (1.0 + target.norm());
        let (lo, hi) = self.image;
        let inside = target.x >= lo.x - slack
            && target.x <= hi.x + slack
            && target.y >= lo.y - slack
            && target.y <= hi.y + slack;
        inside && keep_out.is_none_or(|j| !j.contains_strictly(target + self.last_contact))
    }
}

/// The grids the sweeps are searched on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepGrid {
    /// Largest |sweep| of one push (rad).
    pub max_sweep: f64,
    /// Smallest |sweep| of one push (rad): a smaller turn's centre lies too far along the
    /// locus for any usable band.
    pub min_sweep: f64,
    /// The grid of the free sweep of two-arc sequences (rad, multiples of it).
    pub pair_step: f64,
    /// The grid of the two free sweeps of three-arc sequences (rad).
    pub triple_step: f64,
    /// The grid of the free sweep of two arcs plus an axial push (rad).
    pub mixed_step: f64,
    /// Most pushes per plan, 1..=3.
    pub max_pushes: usize,
}

impl Default for SweepGrid {
    fn default() -> Self {
        let deg = std::f64::consts::PI / 180.0;
        Self {
            max_sweep: 45.0 * deg,
            min_sweep: 0.25 * deg,
            pair_step: 0.25 * deg,
            triple_step: 2.5 * deg,
            mixed_step: 0.5 * deg,
            max_pushes: 3,
        }
    }
}

impl SweepGrid {
    /// The reachability map's grids: every sweep of them lies on the planner's default
    /// grids (each step a multiple of the default's), so whatever the map calls reachable
    /// the planner reaches.
    pub fn coarse() -> Self {
        Self::default().coarsened()
    }

    /// This grid with its steps ×4 (pairs), ×2 (triples) and ×5 (two arcs and an axial
    /// push): a subset of it (1°, 5° and 2.5° from the defaults).
    pub fn coarsened(&self) -> Self {
        Self {
            pair_step: 4.0 * self.pair_step,
            triple_step: 2.0 * self.triple_step,
            mixed_step: 5.0 * self.mixed_step,
            ..*self
        }
    }

    fn usable(&self, sweep: f64) -> bool {
        sweep.abs() >= self.min_sweep && sweep.abs() <= self.max_sweep + 1e-12
    }

    /// The grid values k·step, |k·step| ∈ [min_sweep, max_sweep].
    fn values(&self, step: f64) -> Vec<f64> {
        let n = (self.max_sweep / step + 1e-9).floor() as i64;
        (-n..=n)
            .map(|k| k as f64 * step)
            .filter(|s| self.usable(*s))
            .collect()
    }
}

/// Every push-kind sequence of up to `max_pushes` over the ends given, no two axial
/// pushes in a row (two in a row are one push, or two that cancel).
pub fn templates(ends: &[PegEnd], max_pushes: usize) -> Vec<Vec<(PegEnd, bool)>> {
    let atoms: Vec<(PegEnd, bool)> = ends.iter().flat_map(|&e| [(e, true), (e, false)]).collect();
    let mut out: Vec<Vec<(PegEnd, bool)>> = Vec::new();
    let mut layer: Vec<Vec<(PegEnd, bool)>> = vec![vec![]];
    for _ in 0..max_pushes.min(MAX_PUSHES) {
        let mut next = Vec::new();
        for seq in &layer {
            for &atom in &atoms {
                if let (Some(&(_, false)), false) = (seq.last(), atom.1) {
                    continue;
                }
                let mut s = seq.clone();
                s.push(atom);
                next.push(s);
            }
        }
        out.extend(next.iter().cloned());
        layer = next;
    }
    out
}

/// Every sequence (template with sweeps) whose sweeps sum to `turn`, in order of the
/// number of pushes; `true` in a template marks an arc.
pub fn sequences(ends: &[PegEnd], turn: f64, grid: &SweepGrid, mut visit: impl FnMut(&[PushSpec])) {
    let mut specs: Vec<PushSpec> = Vec::with_capacity(MAX_PUSHES);
    for template in templates(ends, grid.max_pushes) {
        let arcs = template.iter().filter(|t| t.1).count();
        let sweep_sets: Vec<Vec<f64>> = match arcs {
            0 => {
                if turn.abs() <= 1e-12 {
                    vec![vec![]]
                } else {
                    vec![]
                }
            }
            1 => {
                if grid.usable(turn) {
                    vec![vec![turn]]
                } else {
                    vec![]
                }
            }
            2 => {
                let step = if template.len() == 2 {
                    grid.pair_step
                } else {
                    grid.mixed_step
                };
                grid.values(step)
                    .into_iter()
                    .map(|a| vec![a, turn - a])
                    .filter(|v| grid.usable(v[1]))
                    .collect()
            }
            _ => {
                let values = grid.values(grid.triple_step);
                let mut sets = Vec::new();
                for &a in &values {
                    for &b in &values {
                        let c = turn - a - b;
                        if grid.usable(c) {
                            sets.push(vec![a, b, c]);
                        }
                    }
                }
                sets
            }
        };
        for sweeps in sweep_sets {
            specs.clear();
            let mut next = sweeps.iter();
            for &(end, arc) in &template {
                let kind = if arc {
                    PushKind::Arc {
                        sweep: *next.next().unwrap_or(&0.0),
                    }
                } else {
                    PushKind::Axial
                };
                specs.push(PushSpec { end, kind });
            }
            visit(&specs);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn templates_count_every_sequence_without_two_axial_pushes_in_a_row() {
        let both = [PegEnd::Minus, PegEnd::Plus];
        // Length 1: 4; length 2: 16 − 4 axial-axial; length 3: by brute force.
        let all = templates(&both, 3);
        let brute = |n: usize| {
            let mut count = 0;
            for code in 0..4usize.pow(n as u32) {
                let atoms: Vec<usize> = (0..n).map(|i| (code / 4usize.pow(i as u32)) % 4).collect();
                // Odd codes are axial.
                if atoms.windows(2).all(|w| !(w[0] % 2 == 1 && w[1] % 2 == 1)) {
                    count += 1;
                }
            }
            count
        };
        assert_eq!(all.len(), brute(1) + brute(2) + brute(3));
    }

    #[test]
    fn the_coarse_grids_lie_on_the_default_grids() {
        let (fine, coarse) = (SweepGrid::default(), SweepGrid::coarse());
        for (f, c) in [
            (fine.pair_step, coarse.pair_step),
            (fine.triple_step, coarse.triple_step),
            (fine.mixed_step, coarse.mixed_step),
        ] {
            let ratio = c / f;
            assert!((ratio - ratio.round()).abs() < 1e-12, "{c} / {f}");
        }
    }
}
