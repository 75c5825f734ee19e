//! Parsers for the small value syntaxes shared by several subcommands: `X,Y` pairs,
//! comma lists, `START:END:STEP` ranges, complex poles `-1+1i` and gain lists. Each error
//! names what was expected.

use nalgebra::Complex;

use reorient::control::Gains;
use reorient::geometry::Pose;

/// Parse a comma-separated list of finite numbers, e.g. `-10,-0.7`.
pub fn finite_list(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|part| finite_number(part.trim()))
        .collect()
}

/// Parse one finite number; NaN and infinities are refused.
pub fn finite_number(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("`{text}` is not a finite number"))
    }
}

/// A parser for one finite number in `[low, high]`, for clap's `value_parser`: clap names
/// the flag in its message, this says the quantity (`what`) and the range.
pub fn number_in(
    what: &'static str,
    low: f64,
    high: f64,
) -> impl Fn(&str) -> Result<f64, String> + Clone {
    move |text| {
        let value = finite_number(text)?;
        if (low..=high).contains(&value) {
            Ok(value)
        } else {
            Err(format!(
                "{what} must be in [{low}, {high}], got {}",
                text.trim()
            ))
        }
    }
}

/// A number for a message: plain when of everyday size, else in exponent form (1e200 is
/// not printed as 201 digits).
pub fn shown(value: f64) -> String {
    if value == 0.0 || (1e-4..1e9).contains(&value.abs()) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// The largest gain magnitude `--gains` accepts (rad/rad, rad/mm, rad/(mm·s)): the thesis's
/// gains are of order 10 and below; beyond this the closed loop's entries exceed any
/// physical loop, and near 1e300 they overflow.
pub const MAX_GAIN: f64 = 1e6;

/// The largest pole magnitude `--poles` accepts (1/s).
pub const MAX_POLE: f64 = 1e6;

/// Parse `X,Y` into a pair of finite numbers.
pub fn point(text: &str) -> Result<[f64; 2], String> {
    match finite_list(text)?.as_slice() {
        [x, y] => Ok([*x, *y]),
        _ => Err(format!("`{text}` must be two numbers `X,Y`")),
    }
}

/// Parse a pose `X,Y,DEG` (mm, mm, degrees) into a [`Pose`] (radians); `what` names the
/// argument in the message.
pub fn pose(text: &str, what: &str) -> anyhow::Result<Pose> {
    match finite_list(text)
        .map_err(|e| anyhow::anyhow!("{what}: {e}"))?
        .as_slice()
    {
        [x, y, deg] => Ok(Pose::new(*x, *y, deg.to_radians())),
        _ => anyhow::bail!("{what} `{text}` must be X,Y,DEG"),
    }
}

/// Parse gains `KPHI,KD[,KI]`: two or three finite numbers, each of magnitude at most
/// [`MAX_GAIN`].
pub fn gains(text: &str) -> Result<Gains, String> {
    let values = finite_list(text)?;
    if let Some(v) = values.iter().find(|v| v.abs() > MAX_GAIN) {
        return Err(format!(
            "the gain {} is outside the range [-{MAX_GAIN}, {MAX_GAIN}]",
            shown(*v)
        ));
    }
    Gains::from_slice(&values).map_err(|e| e.to_string())
}

/// Parse one complex number: `-2`, `-1+1i`, `-1-0.5i`, `3i` (`j` works as `i`).
pub fn complex_number(text: &str) -> Result<Complex<f64>, String> {
    let text = text.trim();
    let Some(body) = text.strip_suffix(['i', 'j']) else {
        return Ok(Complex::new(finite_number(text)?, 0.0));
    };
    // The imaginary part starts at the last sign that is not the leading one and does not
    // belong to an exponent (`1e-3`).
    let bytes = body.as_bytes();
    let split = (1..bytes.len())
        .rev()
        .find(|&i| matches!(bytes[i], b'+' | b'-') && !matches!(bytes[i - 1], b'e' | b'E'));
    let (re, im) = match split {
        Some(i) => (finite_number(&body[..i])?, &body[i..]),
        None => (0.0, body),
    };
    let im = match im {
        "+" | "" => 1.0,
        "-" => -1.0,
        other => finite_number(other)
            .map_err(|_| format!("`{text}` is not a complex number like -1+2i"))?,
    };
    Ok(Complex::new(re, im))
}

/// A comma-separated list of complex poles.
#[derive(Debug, Clone, PartialEq)]
pub struct PoleList(pub Vec<Complex<f64>>);

/// Parse poles `P1,P2[,P3]`, each as [`complex_number`] of modulus at most [`MAX_POLE`].
pub fn pole_list(text: &str) -> Result<PoleList, String> {
    let poles: Vec<Complex<f64>> = text
        .split(',')
        .map(complex_number)
        .collect::<Result<_, _>>()?;
    if let Some(p) = poles.iter().find(|p| p.norm() > MAX_POLE) {
        return Err(format!(
            "the pole {}{}{}i is farther than {MAX_POLE} from the origin",
            shown(p.re),
            if p.im < 0.0 { "-" } else { "+" },
            shown(p.im.abs())
        ));
    }
    Ok(PoleList(poles))
}

/// A polygon in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon(pub Vec<[f64; 2]>);

/// Parse a polygon `X1,Y1;X2,Y2;X3,Y3;...`.
pub fn polygon(text: &str) -> Result<Polygon, String> {
    text.split(';')
        .map(point)
        .collect::<Result<_, _>>()
        .map(Polygon)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complex_numbers_parse() {
        assert_eq!(complex_number("-1+1i").unwrap(), Complex::new(-1.0, 1.0));
        assert_eq!(complex_number("-1-0.5i").unwrap(), Complex::new(-1.0, -0.5));
        assert_eq!(complex_number("-2").unwrap(), Complex::new(-2.0, 0.0));
        assert_eq!(complex_number("3i").unwrap(), Complex::new(0.0, 3.0));
        assert_eq!(complex_number("-i").unwrap(), Complex::new(0.0, -1.0));
        assert_eq!(
            complex_number("1e-3-2e-1j").unwrap(),
            Complex::new(1e-3, -0.2)
        );
        assert!(complex_number("-1+xi").is_err());
        assert!(complex_number("NaN+1i").is_err());
        assert!(complex_number("1+infi").is_err());
        assert_eq!(pole_list("-1+1i,-1-1i").unwrap().0.len(), 2);
    }

    #[test]
    fn gains_and_polygons_parse() {
        assert_eq!(gains("-10,-0.07,-0.0007").unwrap().k_i, Some(-0.0007));
        assert!(gains("-10").is_err());
        assert!(gains("-10,NaN").is_err());
        assert!(gains("-1e300,-0.1").is_err());
        assert!(gains("-1e6,-0.1").is_ok());
        assert!(pole_list("-1e7,-1").is_err());
        let v0 = number_in("V0", 1e-3, 1e3);
        assert_eq!(v0("10"), Ok(10.0));
        assert!(v0("1e200").is_err() && v0("0").is_err() && v0("nan").is_err());
        assert_eq!(polygon("0,0;1,0;0,1").unwrap().0.len(), 3);
        assert!(polygon("0,0;1").is_err());
    }

    #[test]
    fn point_parses_and_refuses() {
        assert_eq!(point("1.5,-2").unwrap(), [1.5, -2.0]);
        assert!(point("1").is_err());
        assert!(point("1,NaN").is_err());
        assert!(point("1,inf").is_err());
        assert!(point("a,b").is_err());
    }
}
