//! Linear analysis: controllability, observability and eigenvalues (thesis §§4.1, 4.2,
//! 6.1, 6.2).

use nalgebra::{Complex, DMatrix, DVector};

use super::{ControlError, Gains};
use crate::plant::{LinearModel, Plant};

/// Q = [b, A b, …, Aⁿ⁻¹ b] (eqs. 4.2, 6.2).
pub fn controllability_matrix(a: &DMatrix<f64>, b: &DVector<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut q = DMatrix::zeros(n, n);
    let mut column = b.clone();
    for j in 0..n {
        q.set_column(j, &column);
        column = a * column;
    }
    q
}

/// N = [Cᵀ, Aᵀ Cᵀ, …, (Aᵀ)ⁿ⁻¹ Cᵀ] (eqs. 4.3, 6.4), n × (n·p) for p outputs.
pub fn observability_matrix(a: &DMatrix<f64>, c: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let p = c.nrows();
    let mut result = DMatrix::zeros(n, n * p);
    let mut block = c.transpose();
    for j in 0..n {
        result.view_mut((0, j * p), (n, p)).copy_from(&block);
        block = a.transpose() * block;
    }
    result
}

/// Bound on the QR (Schur) and SVD iterations. nalgebra's `complex_eigenvalues` and
/// `singular_values` iterate until convergence with no bound, and on a matrix whose
/// entries overflow when squared (V0 = 1e200 mm/s) or underflow (ρ = 1e-300 mm) they never
/// converge; the matrices here are 2×2 to 4×4, which converge in a few dozen sweeps once
/// scaled.
pub const MAX_SOLVER_ITERATIONS: usize = 1000;

/// The power of two nearest the largest entry of `m`, to divide by so the solvers work on
/// entries of order one (dividing by a power of two is exact, so no accuracy is lost);
/// `None` for a zero matrix. A non-finite entry is refused: nothing meaningful can be
/// computed from it.
fn power_of_two_scale(m: &DMatrix<f64>, what: &'static str) -> Result<Option<f64>, ControlError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(ControlError::NonFiniteMatrix(what));
    }
    let largest = m.amax();
    if largest == 0.0 {
        return Ok(None);
    }
    Ok(Some(2f64.powi(largest.log2().round() as i32)))
}

/// Numerical rank: singular values above n·ε·σ_max, computed on `m` scaled to entries of
/// order one.
pub fn rank(m: &DMatrix<f64>) -> Result<usize, ControlError> {
    let Some(scale) = power_of_two_scale(m, "rank")? else {
        return Ok(0);
    };
    let singular = (m / scale)
        .try_svd(false, false, f64::EPSILON, MAX_SOLVER_ITERATIONS)
        .ok_or(ControlError::NoConvergence("singular values"))?
        .singular_values;
    if singular.iter().any(|s| !s.is_finite()) {
        return Err(ControlError::NoConvergence("singular values"));
    }
    let largest = singular.max();
    let tolerance = m.nrows().max(m.ncols()) as f64 * f64::EPSILON * largest;
    Ok(singular.iter().filter(|s| **s > tolerance).count())
}

/// Eigenvalues of a square matrix, sorted by real part, then imaginary part. The Schur
/// decomposition runs on `m` scaled to entries of order one, with at most
/// [`MAX_SOLVER_ITERATIONS`] sweeps, and the eigenvalues are scaled back; an eigenvalue
/// that is then not finite (it overflowed) is refused, never returned.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, ControlError> {
    let Some(scale) = power_of_two_scale(m, "eigenvalues")? else {
        return Ok(vec![Complex::new(0.0, 0.0); m.nrows()]);
    };
    let schur = (m / scale)
        .try_schur(f64::EPSILON, MAX_SOLVER_ITERATIONS)
        .ok_or(ControlError::NoConvergence("eigenvalues"))?;
    let mut values: Vec<Complex<f64>> = schur
        .complex_eigenvalues()
        .iter()
        .map(|v| v * scale)
        .collect();
    if values
        .iter()
        .any(|v| !(v.re.is_finite() && v.im.is_finite()))
    {
        return Err(ControlError::NonFiniteResult("eigenvalues"));
    }
    values.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
    Ok(values)
}

/// The closed-loop matrix A − b k of u = −k x (eqs. 4.5, 4.9, 6.8).
pub fn closed_loop_matrix(a: &DMatrix<f64>, b: &DVector<f64>, k: &DVector<f64>) -> DMatrix<f64> {
    a - b * k.transpose()
}

/// The linear analysis of a plant under state feedback.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopAnalysis {
    /// Order of the analysed system: 2 for (φ, d), 3 with the integral state h.
    pub order: usize,
    /// Eigenvalues of A (eq. 4.1: a double zero; eq. 6.1: ±i V0/ρ; with h, one more 0).
    pub open_loop: Vec<Complex<f64>>,
    /// Eigenvalues of A − b k.
    pub closed_loop: Vec<Complex<f64>>,
    /// Rank of Q equals the order.
    pub controllable: bool,
    /// Rank of N equals 2 for the plant (φ, d) measured by C = I (eqs. 4.3, 6.4).
    pub observable: bool,
}

/// (A, b) of the linearized plant, of order 2 for (φ, d) or 3 with the integral state.
pub fn linear_system(plant: &Plant, with_integral: bool) -> (DMatrix<f64>, DVector<f64>) {
    let model = LinearModel::of(plant);
    if with_integral {
        model.integral_system()
    } else {
        model.proportional_system()
    }
}

/// Analyse `plant` under `gains`: with k_i, the closed loop of eq. 4.9 (line) or eq. 6.8
/// plus the integral state (arc); without, eqs. 4.5 / 6.8. The feed-forward of eq. 6.7 only
/// shifts the equilibrium, not the eigenvalues.
pub fn analyse_loop(plant: &Plant, gains: &Gains) -> Result<LoopAnalysis, ControlError> {
    let (a, b) = linear_system(plant, gains.k_i.is_some());
    let order = a.nrows();
    let (plant_a, _) = linear_system(plant, false);
    let c = DMatrix::identity(2, 2);
    Ok(LoopAnalysis {
        order,
        open_loop: eigenvalues(&a)?,
        closed_loop: eigenvalues(&closed_loop_matrix(&a, &b, &gains.row()))?,
        controllable: rank(&controllability_matrix(&a, &b))? == order,
        observable: rank(&observability_matrix(&plant_a, &c))? == 2,
    })
}

/// Only the closed-loop eigenvalues, for sweeps: a gain vector of length 2 or 3.
pub fn closed_loop_poles(plant: &Plant, gains: &[f64]) -> Result<Vec<Complex<f64>>, ControlError> {
    let gains = Gains::from_slice(gains)?;
    let (a, b) = linear_system(plant, gains.k_i.is_some());
    eigenvalues(&closed_loop_matrix(&a, &b, &gains.row()))
}

/// Zero-order-hold discretization over a step `dt`: Φ = e^{A Δt} and Γ = ∫₀^Δt e^{A s} ds b,
/// read off the exponential of the block matrix [A b; 0 0]·Δt (Van Loan).
pub fn zero_order_hold(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    dt: f64,
) -> (DMatrix<f64>, DVector<f64>) {
    let n = a.nrows();
    let mut block = DMatrix::zeros(n + 1, n + 1);
    block.view_mut((0, 0), (n, n)).copy_from(a);
    block.view_mut((0, n), (n, 1)).copy_from(b);
    let exp = (block * dt).exp();
    (
        exp.view((0, 0), (n, n)).into_owned(),
        exp.view((0, n), (n, 1)).column(0).into_owned(),
    )
}

/// The z-plane poles of the sampled loop: the law samples the state every `dt` seconds and
/// its input is held (as in [`crate::plant::simulate`]), so the loop is x_{k+1} =
/// (Φ − Γ k) x_k. It is stable when every pole lies inside the unit circle; a continuous
/// design can lose that when the step is long against its fastest pole. Saturation and the
/// dead band are left out, as in the continuous analysis.
pub fn sampled_closed_loop_poles(
    plant: &Plant,
    gains: &Gains,
    dt: f64,
) -> Result<Vec<Complex<f64>>, ControlError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(ControlError::BadSamplingStep(dt));
    }
    let (a, b) = linear_system(plant, gains.k_i.is_some());
    let (phi, gamma) = zero_order_hold(&a, &b, dt);
    eigenvalues(&closed_loop_matrix(&phi, &gamma, &gains.row()))
}

/// The largest pole modulus: the sampled loop is stable when it is below 1.
pub fn spectral_radius(poles: &[Complex<f64>]) -> f64 {
    poles.iter().map(|p| p.norm()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_matrices_are_eqs_4_2_and_4_3() {
        let plant = Plant::straight_line(10.0, 35.0).unwrap();
        let (a, b) = linear_system(&plant, false);
        let q = controllability_matrix(&a, &b);
        let v = 10.0;
        let expected_q = DMatrix::from_row_slice(2, 2, &[-v / 35.0, 0.0, v, -v * v / 35.0]);
        assert!((q - expected_q).abs().max() < 1e-14);
        let n = observability_matrix(&a, &DMatrix::identity(2, 2));
        let expected_n = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, v, 0.0, 1.0, 0.0, 0.0]);
        assert_eq!(n, expected_n);
    }

    #[test]
    fn curvilinear_matrices_are_eqs_6_2_and_6_4() {
        let (v, delta, rho) = (10.0, 35.0, 200.0);
        let plant = Plant::curvilinear(v, delta, rho, [0.0, 0.0]).unwrap();
        let (a, b) = linear_system(&plant, false);
        let q = controllability_matrix(&a, &b);
        let expected_q =
            DMatrix::from_row_slice(2, 2, &[-v / delta, -v * v / (rho * rho), v, -v * v / delta]);
        assert!((q - expected_q).abs().max() < 1e-14);
        let n = observability_matrix(&a, &DMatrix::identity(2, 2));
        let expected_n =
            DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, v, 0.0, 1.0, -v / (rho * rho), 0.0]);
        assert!((n - expected_n).abs().max() < 1e-15);
        // Open loop: ±i V0/ρ (§6.1).
        let open = eigenvalues(&a).unwrap();
        assert!(open[0].re.abs() < 1e-15 && (open[0].im + v / rho).abs() < 1e-12);
        assert!((open[1].im - v / rho).abs() < 1e-12);
    }

    #[test]
    fn zero_order_hold_of_a_double_integrator() {
        // Closed form for A = [0 0; V 0], b = (β, V): Φ = [1 0; VΔt 1],
        // Γ = (βΔt, VΔt + VβΔt²/2).
        let (v, beta, dt) = (10.0, -10.0 / 35.0, 0.3);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, v, 0.0]);
        let b = DVector::from_vec(vec![beta, v]);
        let (phi, gamma) = zero_order_hold(&a, &b, dt);
        let expected_phi = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, v * dt, 1.0]);
        assert!((phi - expected_phi).abs().max() < 1e-13);
        assert!((gamma[0] - beta * dt).abs() < 1e-14);
        assert!((gamma[1] - (v * dt + v * beta * dt * dt / 2.0)).abs() < 1e-13);
    }

    #[test]
    fn rank_sees_a_deficient_matrix() {
        assert_eq!(
            rank(&DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0])),
            Ok(1)
        );
        assert_eq!(rank(&DMatrix::zeros(3, 3)), Ok(0));
        assert_eq!(rank(&DMatrix::identity(3, 3)), Ok(3));
    }

    /// The eigenvalues of [[0, −q], [1, −p]]: the roots of s² + p s + q by the quadratic
    /// formula, written out separately from the solver (complex pair when p² < 4q).
    fn companion_roots(p: f64, q: f64) -> (DMatrix<f64>, [Complex<f64>; 2]) {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, -q, 1.0, -p]);
        let disc = p * p / 4.0 - q;
        let roots = if disc < 0.0 {
            let im = (-disc).sqrt();
            [Complex::new(-p / 2.0, -im), Complex::new(-p / 2.0, im)]
        } else {
            let r = disc.sqrt();
            [
                Complex::new(-p / 2.0 - r, 0.0),
                Complex::new(-p / 2.0 + r, 0.0),
            ]
        };
        (m, roots)
    }

    #[test]
    fn eigenvalues_of_huge_and_tiny_matrices_match_the_quadratic_formula() {
        // s² + 2s + 2 (−1 ± i) scaled by λ: M·λ has the eigenvalues (−1 ± i)·λ. Unscaled,
        // entries of 1e200 overflow when squared inside the QR sweeps and the iteration
        // never converged (issue 20); 1e-200 underflows. Tolerance: 1e-12 relative (the
        // solver is backward stable to a few ε; margin 1e3).
        for lambda in [1e-200, 1e-30, 1.0, 1e30, 1e200] {
            let (m, roots) = companion_roots(2.0, 2.0);
            let values = eigenvalues(&(m * lambda)).unwrap();
            for (got, want) in values.iter().zip(roots) {
                let want = want * lambda;
                assert!(
                    (got - want).norm() <= 1e-12 * want.norm(),
                    "λ = {lambda}: {got} vs {want}"
                );
            }
        }
        // Distinct real roots, entries of mixed magnitude (s² + 3s + 2: −2, −1).
        let (m, roots) = companion_roots(3.0, 2.0);
        let values = eigenvalues(&(m * 1e150)).unwrap();
        for (got, want) in values.iter().zip(roots) {
            assert!((got - want * 1e150).norm() <= 1e-12 * 2e150);
        }
    }

    #[test]
    fn non_finite_matrices_are_refused_not_solved() {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, f64::INFINITY, 1.0, 0.0]);
        assert_eq!(
            eigenvalues(&m),
            Err(ControlError::NonFiniteMatrix("eigenvalues"))
        );
        let m = DMatrix::from_row_slice(2, 2, &[f64::NAN, 0.0, 1.0, 0.0]);
        assert_eq!(rank(&m), Err(ControlError::NonFiniteMatrix("rank")));
        // Eigenvalues that overflow once scaled back: entries near f64::MAX.
        let m = DMatrix::from_row_slice(2, 2, &[f64::MAX, f64::MAX, -f64::MAX, f64::MAX]);
        assert_eq!(
            eigenvalues(&m),
            Err(ControlError::NonFiniteResult("eigenvalues"))
        );
        assert_eq!(eigenvalues(&DMatrix::zeros(3, 3)).unwrap().len(), 3);
    }

    #[test]
    fn rank_is_scale_free() {
        // A rank-one matrix stays rank one at any scale, and the identity full rank; the
        // unscaled SVD of 1e155-sized entries panicked ("Singular value was NaN").
        for lambda in [1e-250, 1e-100, 1e100, 1e250] {
            let deficient = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]) * lambda;
            assert_eq!(rank(&deficient), Ok(1), "λ = {lambda}");
            assert_eq!(rank(&(DMatrix::identity(3, 3) * lambda)), Ok(3));
        }
    }

    #[test]
    fn huge_speed_plant_is_analysed_or_refused_never_nan() {
        // V0 = 1e155 overflows V0² in the controllability matrix: a stated error. The loop
        // at V0 = 1e200 on the arc (issue 20's hang) must end, with poles or an error.
        let plant = Plant::straight_line(1e155, 35.0).unwrap();
        let gains = Gains::from_slice(&[-10.0, -0.1]).unwrap();
        assert_eq!(
            analyse_loop(&plant, &gains),
            Err(ControlError::NonFiniteMatrix("rank"))
        );
        let plant = Plant::curvilinear(1e200, 35.0, 200.0, [0.0, 0.0]).unwrap();
        let gains = Gains::from_slice(&[-10.0, -0.1, -0.001]).unwrap();
        if let Ok(report) = analyse_loop(&plant, &gains) {
            assert!(
                report
                    .closed_loop
                    .iter()
                    .all(|p| p.re.is_finite() && p.im.is_finite())
            );
        }
    }
}
