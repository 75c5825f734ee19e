//! The tactile image as half-block cells: each terminal cell shows two taxel rows, the
//! upper as the foreground of `▀` and the lower as its background, so the 44×44 array
//! fills 44 columns × 22 rows.
//!
//! Two images: [`raw_colours`], the raw levels through a heat ramp (black → purple → red →
//! orange → pale yellow); [`contact_colours`], the thresholded image with the pose stage's
//! centroid, principal axis and Hough edge lines drawn over it.

use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::widgets::Widget;

use crate::tactile::image::PAD_PITCH_MM as PITCH_MM;
use crate::telemetry::records::{FrameRecord, PoseSummary};

/// Colours of the thresholded image and its overlays.
pub const OFF: Color = Color::Rgb(28, 28, 36);
pub const ON: Color = Color::Rgb(200, 200, 200);
pub const CENTROID: Color = Color::Rgb(255, 40, 40);
pub const AXIS: Color = Color::Rgb(255, 220, 0);
pub const EDGE: Color = Color::Rgb(0, 200, 255);
/// The estimated peg centre (from the contact pose and the arm), beside the centroid.
pub const PEG_CENTRE: Color = Color::Rgb(60, 255, 90);

/// What an overlay marks, for its glyph when colours are off (NO_COLOR) and the legend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Mark {
    Edge,
    Axis,
    PegCentre,
    Centroid,
}

impl Mark {
    /// The glyph drawn in a cell holding this mark when colours are off.
    pub fn glyph(self) -> &'static str {
        match self {
            Mark::Edge => "#",
            Mark::Axis => ":",
            Mark::PegCentre => "+",
            Mark::Centroid => "@",
        }
    }

    pub fn colour(self) -> Color {
        match self {
            Mark::Edge => EDGE,
            Mark::Axis => AXIS,
            Mark::PegCentre => PEG_CENTRE,
            Mark::Centroid => CENTROID,
        }
    }
}

/// Whether colours are off: `NO_COLOR` set to anything non-empty (no-color.org).
pub fn colours_off() -> bool {
    std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty())
}

/// The heat ramp's stops (level, colour), levels 0–255.
const RAMP: [(f64, [f64; 3]); 5] = [
    (0.0, [0.0, 0.0, 4.0]),
    (64.0, [87.0, 16.0, 110.0]),
    (128.0, [188.0, 55.0, 84.0]),
    (192.0, [249.0, 142.0, 9.0]),
    (255.0, [252.0, 255.0, 164.0]),
];

/// The colour of a raw level: linear between the ramp's stops.
pub fn level_colour(level: u8) -> Color {
    let l = f64::from(level);
    let i = RAMP
        .iter()
        .rposition(|(at, _)| *at <= l)
        .unwrap_or(0)
        .min(RAMP.len() - 2);
    let ((a, ca), (b, cb)) = (RAMP[i], RAMP[i + 1]);
    let f = (l - a) / (b - a);
    let mix = |k: usize| (ca[k] + f * (cb[k] - ca[k])).round() as u8;
    Color::Rgb(mix(0), mix(1), mix(2))
}

/// A taxel image: a colour per taxel, row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct TaxelImage {
    pub rows: usize,
    pub cols: usize,
    pub colours: Vec<Color>,
    /// The overlay on each taxel, if any (the topmost drawn).
    pub marks: Vec<Option<Mark>>,
}

/// The raw levels as heat colours; `None` for a frame without raw levels.
pub fn raw_colours(frame: &FrameRecord) -> Option<TaxelImage> {
    let raw = frame.raw.as_ref()?;
    Some(TaxelImage {
        rows: usize::from(frame.rows),
        cols: usize::from(frame.cols),
        colours: raw.iter().map(|&l| level_colour(l)).collect(),
        marks: vec![None; raw.len()],
    })
}

/// Which edge lines a pose's picture draws, and their name for the legend: for a pose
/// from the grey levels, its footprint's sides and ends (the estimate in use; Hough lines,
/// if any, are the binary estimate's it started from); else the Hough pairing's when it
/// ran, else the chosen footprint's.
pub fn edge_lines(pose: &PoseSummary) -> (&[crate::telemetry::records::LineRecord], &'static str) {
    if pose.source == "grey" && !pose.footprint_lines.is_empty() {
        (&pose.footprint_lines, "grey fit edges")
    } else if pose.lines.is_empty() {
        (&pose.footprint_lines, "fit edges")
    } else {
        (&pose.lines, "Hough")
    }
}

/// The thresholded image with the pose drawn over it: the edge lines ([`edge_lines`]),
/// then the axis, then the centroid on top.
pub fn contact_colours(frame: &FrameRecord, pose: Option<&PoseSummary>) -> TaxelImage {
    contact_picture(frame, pose, None)
}

/// [`contact_colours`] with the estimated peg centre (pad frame, mm) marked too.
pub fn contact_picture(
    frame: &FrameRecord,
    pose: Option<&PoseSummary>,
    peg_centre: Option<[f64; 2]>,
) -> TaxelImage {
    let (rows, cols) = (usize::from(frame.rows), usize::from(frame.cols));
    let mut colours: Vec<Color> = (0..rows * cols)
        .map(|k| {
            if frame.bits.get(k) == Some(&1) {
                ON
            } else {
                OFF
            }
        })
        .collect();
    let mut marks = vec![None; rows * cols];
    let mut paint = |x: f64, y: f64, mark: Mark| {
        if let Some(k) = taxel_at(x, y, rows, cols) {
            colours[k] = mark.colour();
            marks[k] = Some(mark);
        }
    };
    if let Some(pose) = pose {
        let reach = rows.max(cols) as f64 * PITCH_MM * 1.5;
        for line in edge_lines(pose).0 {
            let (s, c) = line.theta_rad.sin_cos();
            let foot = [line.rho_mm * c, line.rho_mm * s];
            trace(foot, [-s, c], reach, &mut |x, y| paint(x, y, Mark::Edge));
        }
        let (s, c) = pose.angle_rad.sin_cos();
        trace(pose.centre_mm, [c, s], reach, &mut |x, y| {
            paint(x, y, Mark::Axis)
        });
    }
    // The estimated peg centre as a plus of five taxels, the centroid on top.
    if let Some([x, y]) = peg_centre {
        for (dx, dy) in [(0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            paint(x + dx * PITCH_MM, y + dy * PITCH_MM, Mark::PegCentre);
        }
    }
    if let Some(pose) = pose {
        paint(pose.centre_mm[0], pose.centre_mm[1], Mark::Centroid);
    }
    TaxelImage {
        rows,
        cols,
        colours,
        marks,
    }
}

/// Points every quarter taxel along the line through `p` with direction `dir`, out to
/// `reach` mm either side.
fn trace(p: [f64; 2], dir: [f64; 2], reach: f64, visit: &mut impl FnMut(f64, f64)) {
    let step = PITCH_MM / 4.0;
    let n = (reach / step).ceil() as i64;
    for i in -n..=n {
        let t = i as f64 * step;
        visit(p[0] + t * dir[0], p[1] + t * dir[1]);
    }
}

/// The row-major index of the taxel containing pad point (x, y) mm, if on the pad.
fn taxel_at(x: f64, y: f64, rows: usize, cols: usize) -> Option<usize> {
    let (c, r) = ((x / PITCH_MM).floor(), (y / PITCH_MM).floor());
    (c >= 0.0 && r >= 0.0 && (c as usize) < cols && (r as usize) < rows)
        .then(|| r as usize * cols + c as usize)
}

/// The half-block widget of a [`TaxelImage`]. With `plain` (colours off) each cell is
/// a glyph instead: the mark of an overlay it holds ([`Mark::glyph`]), else a shade for
/// how bright its two taxels are.
pub struct HeatMap<'a> {
    pub image: &'a TaxelImage,
    pub plain: bool,
}

/// The shade of a colour's brightness, for the plain image.
fn shade(colours: &[Color]) -> &'static str {
    let luma = |c: &Color| match c {
        Color::Rgb(r, g, b) => {
            0.299 * f64::from(*r) + 0.587 * f64::from(*g) + 0.114 * f64::from(*b)
        }
        _ => 0.0,
    };
    let mean = colours.iter().map(luma).sum::<f64>() / colours.len().max(1) as f64;
    match mean {
        m if m < 40.0 => " ",
        m if m < 90.0 => "░",
        m if m < 140.0 => "▒",
        m if m < 190.0 => "▓",
        _ => "█",
    }
}

impl Widget for HeatMap<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let img = self.image;
        for cell_row in 0..img.rows.div_ceil(2) {
            for col in 0..img.cols {
                let (x, y) = (area.x + col as u16, area.y + cell_row as u16);
                if col as u16 >= area.width || cell_row as u16 >= area.height {
                    continue;
                }
                let at = |r: usize| img.colours.get(r * img.cols + col).copied();
                let upper = at(2 * cell_row).unwrap_or(Color::Reset);
                let lower = if 2 * cell_row + 1 < img.rows {
                    at(2 * cell_row + 1).unwrap_or(Color::Reset)
                } else {
                    Color::Reset
                };
                let Some(cell) = buf.cell_mut((x, y)) else {
                    continue;
                };
                if self.plain {
                    let mark = |r: usize| img.marks.get(r * img.cols + col).copied().flatten();
                    let top = mark(2 * cell_row).max(mark(2 * cell_row + 1));
                    let pair: Vec<Color> = [upper, lower]
                        .into_iter()
                        .filter(|c| *c != Color::Reset)
                        .collect();
                    cell.set_symbol(top.map_or_else(|| shade(&pair), Mark::glyph));
                } else {
                    cell.set_symbol("▀").set_fg(upper).set_bg(lower);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::telemetry::records::LineRecord;

    fn summary(source: &str) -> PoseSummary {
        let line = |rho_mm| LineRecord {
            rho_mm,
            theta_rad: 0.0,
        };
        PoseSummary {
            centre_mm: [27.9, 27.9],
            angle_rad: 0.0,
            moments_angle_rad: 0.0,
            hough_angle_rad: Some(0.0),
            width_mm: Some(6.35),
            source: source.into(),
            confidence: 1.0,
            clipped: true,
            area_mm2: 300.0,
            lines: vec![line(1.0), line(2.0)],
            footprint_lines: vec![line(3.0), line(4.0)],
        }
    }

    #[test]
    fn a_grey_pose_draws_its_own_footprint_not_the_binary_hough_lines() {
        let grey = summary("grey");
        let (lines, name) = edge_lines(&grey);
        assert_eq!((lines, name), (&grey.footprint_lines[..], "grey fit edges"));
        let binary = summary("hough");
        let (lines, name) = edge_lines(&binary);
        assert_eq!((lines, name), (&binary.lines[..], "Hough"));
    }
}
