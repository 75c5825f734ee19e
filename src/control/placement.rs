//! Pole placement for a single-input system: Bass–Gura (eq. 4.10) and Ackermann.
//!
//! Both give the row k of u = −k x that makes the characteristic polynomial of A − b k
//! have the requested roots.

use nalgebra::{Complex, DMatrix, DVector};

use super::ControlError;
use super::analysis::{controllability_matrix, linear_system, rank};
use crate::plant::Plant;

/// Coefficients (a₁, …, aₙ) of the monic polynomial sⁿ + a₁ sⁿ⁻¹ + … + aₙ with the given
/// roots. The roots must be finite and closed under conjugation (so the coefficients are
/// real); a pair matches when the two agree to 1e-9 relative.
pub fn polynomial_from_roots(roots: &[Complex<f64>]) -> Result<Vec<f64>, ControlError> {
    if let Some(p) = roots
        .iter()
        .find(|p| !(p.re.is_finite() && p.im.is_finite()))
    {
        return Err(ControlError::NonFinitePole { re: p.re, im: p.im });
    }
    check_conjugate_closed(roots)?;
    // Multiply out Π (s − pᵢ), highest power first.
    let mut coefficients = vec![Complex::new(1.0, 0.0)];
    for root in roots {
        let mut next = coefficients.clone();
        next.push(Complex::new(0.0, 0.0));
        for (i, c) in coefficients.iter().enumerate() {
            next[i + 1] -= c * root;
        }
        coefficients = next;
    }
    Ok(coefficients[1..].iter().map(|c| c.re).collect())
}

fn check_conjugate_closed(roots: &[Complex<f64>]) -> Result<(), ControlError> {
    let mut used = vec![false; roots.len()];
    for i in 0..roots.len() {
        let p = roots[i];
        let tolerance = 1e-9 * p.norm().max(1.0);
        if used[i] || p.im.abs() <= tolerance {
            continue;
        }
        let partner = (0..roots.len())
            .find(|&j| j != i && !used[j] && (roots[j] - p.conj()).norm() <= tolerance);
        match partner {
            Some(j) => {
                used[i] = true;
                used[j] = true;
            }
            None => return Err(ControlError::NotConjugateClosed { re: p.re, im: p.im }),
        }
    }
    Ok(())
}

/// Coefficients (a₁, …, aₙ) of det(sI − A), by the Faddeev–LeVerrier recursion.
pub fn characteristic_polynomial(a: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let identity = DMatrix::<f64>::identity(n, n);
    let mut m = DMatrix::<f64>::zeros(n, n);
    let mut previous = 1.0;
    let mut coefficients = Vec::with_capacity(n);
    for k in 1..=n {
        m = a * &m + &identity * previous;
        previous = -(a * &m).trace() / k as f64;
        coefficients.push(previous);
    }
    coefficients
}

/// Bass–Gura (eq. 4.10): k = [(Q W)ᵀ]⁻¹ (â − a), with Q the controllability matrix, a and
/// â the open-loop and desired coefficients, and W the upper-triangular Toeplitz matrix
/// with first row (1, a₁, …, aₙ₋₁).
pub fn bass_gura(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    poles: &[Complex<f64>],
) -> Result<DVector<f64>, ControlError> {
    let (q, desired) = prepare(a, b, poles)?;
    let n = a.nrows();
    let open = characteristic_polynomial(a);
    let w = DMatrix::from_fn(n, n, |i, j| match j.checked_sub(i) {
        Some(0) => 1.0,
        Some(offset) => open[offset - 1],
        None => 0.0,
    });
    let difference = DVector::from_iterator(n, desired.iter().zip(&open).map(|(d, o)| d - o));
    solve(&(q * w).transpose(), &difference, n)
}

/// Ackermann's formula: k = eₙᵀ Q⁻¹ α(A), with α the desired characteristic polynomial.
pub fn ackermann(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    poles: &[Complex<f64>],
) -> Result<DVector<f64>, ControlError> {
    let (q, desired) = prepare(a, b, poles)?;
    let n = a.nrows();
    // α(A) = Aⁿ + â₁ Aⁿ⁻¹ + … + âₙ I by Horner's rule.
    let alpha = desired
        .iter()
        .fold(DMatrix::<f64>::identity(n, n), |acc, c| {
            a * acc + DMatrix::<f64>::identity(n, n) * *c
        });
    // kᵀ = α(A)ᵀ (Q⁻¹)ᵀ eₙ: solve Qᵀ y = eₙ, then k = α(A)ᵀ y.
    let mut last = DVector::zeros(n);
    last[n - 1] = 1.0;
    let y = solve(&q.transpose(), &last, n)?;
    let k = alpha.transpose() * y;
    if k.iter().all(|v| v.is_finite()) {
        Ok(k)
    } else {
        Err(ControlError::NonFiniteResult("pole placement"))
    }
}

fn prepare(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    poles: &[Complex<f64>],
) -> Result<(DMatrix<f64>, Vec<f64>), ControlError> {
    let order = a.nrows();
    if poles.len() != order {
        return Err(ControlError::PoleCount {
            got: poles.len(),
            order,
        });
    }
    let desired = polynomial_from_roots(poles)?;
    let q = controllability_matrix(a, b);
    let q_rank = rank(&q)?;
    if q_rank < order {
        return Err(ControlError::Uncontrollable {
            rank: q_rank,
            order,
        });
    }
    Ok((q, desired))
}

fn solve(m: &DMatrix<f64>, rhs: &DVector<f64>, order: usize) -> Result<DVector<f64>, ControlError> {
    let solution = m.clone().lu().solve(rhs);
    match solution {
        Some(x) if x.iter().all(|v| v.is_finite()) => Ok(x),
        Some(_) => Err(ControlError::NonFiniteResult("pole placement")),
        None => Err(ControlError::Uncontrollable {
            rank: rank(m)?,
            order,
        }),
    }
}

/// Gains from both methods for a plant.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    pub bass_gura: DVector<f64>,
    pub ackermann: DVector<f64>,
}

/// Place the poles of `plant`: two poles for (φ, d) (eq. 4.4), three for (φ, d, h) with the
/// integral term (eq. 4.6; for the arc, eq. 6.7 plus h).
pub fn place_plant_poles(plant: &Plant, poles: &[Complex<f64>]) -> Result<Placement, ControlError> {
    if !(2..=3).contains(&poles.len()) {
        return Err(ControlError::PoleCount {
            got: poles.len(),
            order: if poles.len() < 2 { 2 } else { 3 },
        });
    }
    let (a, b) = linear_system(plant, poles.len() == 3);
    Ok(Placement {
        bass_gura: bass_gura(&a, &b, poles)?,
        ackermann: ackermann(&a, &b, poles)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex<f64> {
        Complex::new(re, im)
    }

    #[test]
    fn thesis_bass_gura_example() {
        // §4.3.1 with V0 = 10, δ = 35 (ARCHITECTURE.md): s² + 2s + 2, i.e. −1 ± i, gives
        // k = (−31.5, −0.7) exactly (the thesis prints −31.54).
        let plant = Plant::straight_line(10.0, 35.0).unwrap();
        let placed = place_plant_poles(&plant, &[c(-1.0, 1.0), c(-1.0, -1.0)]).unwrap();
        assert!(
            (placed.bass_gura[0] + 31.5).abs() < 1e-12 && (placed.bass_gura[1] + 0.7).abs() < 1e-12
        );
        assert!((placed.ackermann - placed.bass_gura).abs().max() < 1e-12);
    }

    #[test]
    fn polynomials() {
        assert_eq!(
            polynomial_from_roots(&[c(-1.0, 1.0), c(-1.0, -1.0)]).unwrap(),
            vec![2.0, 2.0]
        );
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(characteristic_polynomial(&a), vec![-5.0, -2.0]);
        assert!(matches!(
            polynomial_from_roots(&[c(-1.0, 1.0), c(-2.0, -1.0)]),
            Err(ControlError::NotConjugateClosed { .. })
        ));
        assert!(matches!(
            polynomial_from_roots(&[c(f64::NAN, 0.0)]),
            Err(ControlError::NonFinitePole { .. })
        ));
    }

    #[test]
    fn uncontrollable_pair_is_refused() {
        // b excites only the first of two decoupled integrators.
        let a = DMatrix::zeros(2, 2);
        let b = DVector::from_vec(vec![1.0, 0.0]);
        let poles = [c(-1.0, 0.0), c(-2.0, 0.0)];
        assert_eq!(
            bass_gura(&a, &b, &poles),
            Err(ControlError::Uncontrollable { rank: 1, order: 2 })
        );
        assert_eq!(
            ackermann(&a, &b, &poles),
            Err(ControlError::Uncontrollable { rank: 1, order: 2 })
        );
    }
}
