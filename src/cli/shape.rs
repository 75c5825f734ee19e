//! The `--shape SPEC` syntax shared by the mechanics subcommands.

use std::path::Path;

use anyhow::{Context, Result, anyhow, bail};
use reorient::geometry::Vec2;
use reorient::geometry::pad::PAD_TAXELS;
use reorient::mechanics::{ContactRegion, PressureGrid};

use super::parse::finite_list;

/// The largest coordinate or size accepted in a shape (mm): ten metres.
pub const MAX_SHAPE_MM: f64 = 1e4;

/// Help text for `--shape`.
pub const SHAPE_HELP: &str = "\
Contact region, in mm in the shape's own coordinates (each number within ±10000), with
uniform pressure:
  rect:W,H                 the rectangle [0,W]×[0,H] (corner at the origin)
  ellipse:A,B              centred at the origin, semi-axes A along x and B along y
  polygon:X1,Y1;X2,Y2;...  any simple polygon (quote it: the shell splits at ';')
  grid:FILE                a 44×44 pressure image (PGM or PNG, grey level = pressure)
                           on the 1.27 mm pad: pixel row r, column c is the taxel at
                           [c·1.27, (c+1)·1.27] × [r·1.27, (r+1)·1.27]";

/// Parse a shape spec into a contact region.
pub fn parse_shape(spec: &str) -> Result<ContactRegion> {
    let (kind, rest) = spec.split_once(':').ok_or_else(|| {
        anyhow!("shape `{spec}` must look like rect:W,H, ellipse:A,B, polygon:... or grid:FILE")
    })?;
    let numbers = |text: &str| {
        let values = finite_list(text).map_err(|e| anyhow!("shape `{spec}`: {e}"))?;
        match values.iter().find(|v| v.abs() > MAX_SHAPE_MM) {
            // Beyond this the region's moments (sizes to the fourth power) overflow
            // long before 1e200.
            Some(v) => bail!(
                "shape `{spec}`: {} mm is outside ±{MAX_SHAPE_MM} mm",
                super::parse::shown(*v)
            ),
            None => Ok(values),
        }
    };
    let region = match kind {
        "rect" => match numbers(rest)?.as_slice() {
            [w, h] if *w > 0.0 && *h > 0.0 => ContactRegion::rectangle(*w, *h, 1.0)?,
            [_, _] => bail!("shape `{spec}`: rectangle sides must be positive"),
            _ => bail!("shape `{spec}`: a rectangle is rect:W,H"),
        },
        "ellipse" => match numbers(rest)?.as_slice() {
            [a, b] => ContactRegion::ellipse(Vec2::new(0.0, 0.0), *a, *b, 0.0, 1.0)?,
            _ => bail!("shape `{spec}`: an ellipse is ellipse:A,B"),
        },
        "polygon" => {
            let vertices = rest
                .split(';')
                .filter(|v| !v.trim().is_empty())
                .map(|v| match numbers(v)?.as_slice() {
                    [x, y] => Ok(Vec2::new(*x, *y)),
                    _ => Err(anyhow!("shape `{spec}`: vertex `{v}` must be X,Y")),
                })
                .collect::<Result<Vec<_>>>()?;
            ContactRegion::polygon(&vertices, 1.0).with_context(|| format!("shape `{spec}`"))?
        }
        "grid" => ContactRegion::grid(read_pressure_image(Path::new(rest))?)?,
        other => bail!("shape `{spec}`: unknown kind `{other}` (rect, ellipse, polygon, grid)"),
    };
    Ok(region)
}

/// Read a 44×44 grey image (PGM or PNG, 8 or 16 bit) as a pad pressure grid.
pub fn read_pressure_image(path: &Path) -> Result<PressureGrid> {
    let image = image::ImageReader::open(path)
        .with_context(|| format!("cannot open pressure image {}", path.display()))?
        .with_guessed_format()
        .with_context(|| format!("cannot read pressure image {}", path.display()))?
        .decode()
        .with_context(|| format!("{} is not a readable PGM or PNG image", path.display()))?;
    let grey = image.to_luma16();
    let (w, h) = grey.dimensions();
    if w as usize != PAD_TAXELS || h as usize != PAD_TAXELS {
        bail!(
            "pressure image {} is {w}×{h}; the pad is {PAD_TAXELS}×{PAD_TAXELS}",
            path.display()
        );
    }
    let values = grey.pixels().map(|p| f64::from(p.0[0])).collect();
    PressureGrid::pad(values).with_context(|| format!("pressure image {}", path.display()))
}
