//! Synthetic tactile frames of a peg of known pose, for the accuracy test, the benchmark
//! and the OpenCV comparison.
//!
//! [`render_frame`] renders through the sensor crate's array model
//! (`reorient_sensor::array::ArrayModel`, the model behind the simulated scanner): the
//! peg's footprint is a contact region under a uniform grip pressure, each taxel reads its
//! exactly covered share of it through the force–resistance curve and the readout chain
//! (thesis appendix A2), and the comparator thresholds the voltage. "Clean" is the ideal
//! array (no creep, uniform gain, no read noise) with the grip pressure chosen so that a
//! half-covered taxel sits exactly on the threshold ([`half_coverage_pressure_kpa`]).
//!
//! Since every stage of that chain is monotone in the covered share, the comparator then
//! fires exactly when the coverage reaches ½: the model's clean frame *is* "exact coverage
//! above ½" ([`render_by_coverage`], by `PressureGrid::rasterise_polygon`), except on a
//! taxel covered by exactly one half (a set of poses of measure zero). The accuracy test
//! checks that on its frames.

use crate::geometry::{Vec2, clip_to_box, rotation};
use crate::mechanics::PressureGrid;
use crate::tactile::footprint::polygon_area_centroid;
use crate::tactile::image::TAXEL_COUNT;
use crate::tactile::{ContactImage, PAD_PITCH_MM, PAD_SIZE_MM, PAD_TAXELS};
use reorient_sensor::array::{
    ArrayModel, ArrayParams, ContactRegion, Polygon, TaxelLayout, load_for_pressure_n,
};

/// A peg's size (mm).
#[derive(Debug, Clone, Copy)]
pub struct Peg {
    pub name: &'static str,
    pub width: f64,
    pub length: f64,
}

/// The ¼" × 3" peg of the default scenario and a smaller one that fits on the pad.
pub const PEGS: [Peg; 2] = [
    Peg {
        name: "6.35x76.2",
        width: 6.35,
        length: 76.2,
    },
    Peg {
        name: "4x40",
        width: 4.0,
        length: 40.0,
    },
];

/// A peg's pose on the pad: the centre of its footprint (mm) and its axis angle (rad).
#[derive(Debug, Clone, Copy)]
pub struct PegPose {
    pub centre: Vec2,
    pub angle: f64,
}

/// The footprint rectangle, counter-clockwise.
pub fn footprint(peg: &Peg, pose: &PegPose) -> Vec<Vec2> {
    let rot = rotation(pose.angle);
    let (hl, hw) = (0.5 * peg.length, 0.5 * peg.width);
    [(-hl, -hw), (hl, -hw), (hl, hw), (-hl, hw)]
        .iter()
        .map(|&(x, y)| pose.centre + rot * Vec2::new(x, y))
        .collect()
}

/// The comparator level of the clean frames: the scanner's default threshold.
pub const CLEAN_THRESHOLD: u8 = 27;

/// The grip pressure (kPa) under which a half-covered taxel of an ideal array reads
/// exactly the comparator's switching voltage for `level`: the force–resistance curve
/// R(p) = R_sat + R_ref (p_ref/p)^n inverted at the conductance the threshold DAC
/// stands for (volts = supply · feedback · G, `Readout::volts`), doubled.
pub fn half_coverage_pressure_kpa(params: &ArrayParams, level: u8) -> f64 {
    let readout = params.readout;
    let conductance_ms =
        readout.threshold_volts(level) / (readout.supply_v * readout.feedback_kohm);
    let curve = params.curve;
    let excess = (1.0 / conductance_ms - curve.saturation_kohm) / curve.reference_kohm;
    2.0 * curve.reference_kpa / excess.powf(1.0 / curve.exponent)
}

/// The clean frame the array model reports for the peg at `pose` (see the module doc):
/// the ideal array, the footprint carrying the half-coverage grip, thresholded at
/// [`CLEAN_THRESHOLD`].
pub fn render_frame(peg: &Peg, pose: &PegPose) -> ContactImage {
    let layout = TaxelLayout::default();
    let params = ArrayParams::ideal();
    let mut model = ArrayModel::new(layout, params).expect("the ideal array is valid");
    let vertices = footprint(peg, pose).iter().map(|p| [p.x, p.y]).collect();
    let polygon = Polygon::new(vertices).expect("a rectangle is a polygon");
    let on_pad = polygon.area_in_rect(&layout.pad());
    let pressure = half_coverage_pressure_kpa(&params, CLEAN_THRESHOLD);
    let region =
        ContactRegion::new(polygon, load_for_pressure_n(pressure, on_pad)).expect("a finite load");
    let sensed = model.sense(0.0, &[region]).expect("time 0 is valid");
    ContactImage::from_bits(
        (0..TAXEL_COUNT)
            .map(|k| sensed.comparator(k, CLEAN_THRESHOLD))
            .collect(),
    )
    .expect("44×44 taxels")
}

/// Each taxel's exactly covered share of the footprint of `peg` at `pose`.
fn coverage_grid(peg: &Peg, pose: &PegPose) -> PressureGrid {
    PressureGrid::rasterise_polygon(
        PAD_TAXELS,
        PAD_TAXELS,
        PAD_PITCH_MM,
        Vec2::new(0.0, 0.0),
        &footprint(peg, pose),
        1.0,
    )
    .expect("a rectangle rasterises")
}

/// The benchmark's poses (benches/tactile.rs, examples/pose_paths.rs): 32 per peg, the
/// centre over the pad inset by 8 mm (the long peg) or 10 mm, contacts at least 5 widths
/// long, seeded 0xBE7C + the peg's index.
pub fn benchmark_poses() -> Vec<(Peg, PegPose)> {
    PEGS.into_iter()
        .enumerate()
        .flat_map(|(i, peg)| {
            let inset = if peg.length > 60.0 { 8.0 } else { 10.0 };
            random_poses(&peg, 32, 0xBE7C + i as u64, inset, 5.0)
                .into_iter()
                .map(move |pose| (peg, pose))
        })
        .collect()
}

/// The frame of exact coverage above ½: each taxel on when the footprint covers more
/// than half its square (`PressureGrid::rasterise_polygon`).
pub fn render_by_coverage(peg: &Peg, pose: &PegPose) -> ContactImage {
    let grid = coverage_grid(peg, pose);
    ContactImage::from_bits(grid.values().iter().map(|&v| v > 0.5).collect()).expect("44×44 values")
}

/// A raw frame whose levels are linear in each taxel's exactly covered share
/// (`PressureGrid::rasterise_polygon`): `background + (full − background)·share`, 8-bit
/// rounded, thresholded at the midpoint (the benchmark's grey-level frames).
pub fn render_grey_frame(peg: &Peg, pose: &PegPose, background: u8, full: u8) -> ContactImage {
    let grid = coverage_grid(peg, pose);
    let (b, f) = (f64::from(background), f64::from(full));
    let levels = grid
        .values()
        .iter()
        .map(|&share| (b + (f - b) * share).round().clamp(0.0, 255.0) as u8)
        .collect();
    let threshold = ((u16::from(background) + u16::from(full)) / 2) as u8;
    ContactImage::from_raw(levels, threshold).expect("44×44 values")
}

/// Area (mm²) and centroid of the true contact region: the footprint clipped to the pad.
pub fn true_contact(peg: &Peg, pose: &PegPose) -> Option<(f64, Vec2)> {
    let piece = clip_to_box(&footprint(peg, pose), 0.0, PAD_SIZE_MM, 0.0, PAD_SIZE_MM);
    polygon_area_centroid(&piece)
}

/// SplitMix64 (Steele, Lea and Flood 2014): a small seeded generator, so the frames are
/// the same on every machine.
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// Random poses of `peg`: angle uniform over a half turn, centre uniform over the pad
/// inset by `inset` mm, kept when the contact region is at least `min_aspect` widths long
/// (a shorter patch, e.g. a corner of the peg's end, has no axis to speak of).
pub fn random_poses(
    peg: &Peg,
    count: usize,
    seed: u64,
    inset: f64,
    min_aspect: f64,
) -> Vec<PegPose> {
    let mut rng = SplitMix64(seed);
    let mut poses = Vec::with_capacity(count);
    while poses.len() < count {
        let pose = PegPose {
            centre: Vec2::new(
                rng.range(inset, PAD_SIZE_MM - inset),
                rng.range(inset, PAD_SIZE_MM - inset),
            ),
            angle: rng.range(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
        };
        if true_contact(peg, &pose)
            .is_some_and(|(area, _)| area >= min_aspect * peg.width * peg.width)
        {
            poses.push(pose);
        }
    }
    poses
}

/// A slowly turning grasp of `peg`: `count` poses about a centre that drifts by a
/// millimetre (as a peg rolling in the jaws), the angle turning from −20° to 80° in equal
/// steps (0.4° at 250 frames), so that it passes through the axis-aligned and slope-½ and
/// slope-1 angles, where a binary frame pins the angle worst, and does not jump between
/// frames as random poses do. A pose whose contact is shorter than `min_aspect` widths²
/// is left out.
pub fn turning_grasp_poses(peg: &Peg, count: usize, min_aspect: f64) -> Vec<PegPose> {
    let step = 100.0 / count.max(1) as f64;
    (0..count)
        .map(|k| PegPose {
            centre: Vec2::new(27.0 + (0.01 * k as f64).sin(), 29.5),
            angle: (-20.0 + step * k as f64).to_radians(),
        })
        .filter(|pose| {
            true_contact(peg, pose)
                .is_some_and(|(area, _)| area >= min_aspect * peg.width * peg.width)
        })
        .collect()
}

/// The frame with `count` distinct taxels flipped, chosen by `rng`.
pub fn flip_taxels(image: &ContactImage, count: usize, rng: &mut SplitMix64) -> ContactImage {
    let mut bits = image.bits().to_vec();
    let mut flipped = vec![false; TAXEL_COUNT];
    let mut done = 0;
    while done < count {
        let k = (rng.next_u64() % TAXEL_COUNT as u64) as usize;
        if !flipped[k] {
            flipped[k] = true;
            bits[k] = !bits[k];
            done += 1;
        }
    }
    ContactImage::from_bits(bits).expect("same size")
}

/// The frame as a plain PBM (P1), a 1 (black) for contact, row 0 first.
pub fn pbm_text(image: &ContactImage) -> String {
    let mut text = String::from("P1\n44 44\n");
    for row in image.bits().chunks(PAD_TAXELS) {
        let cells: Vec<&str> = row.iter().map(|&b| if b { "1" } else { "0" }).collect();
        text.push_str(&cells.join(" "));
        text.push('\n');
    }
    text
}
