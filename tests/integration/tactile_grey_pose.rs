//! Accuracy of the grey-level pose (issue 18 item 1) on frames whose levels are linear in
//! each taxel's exactly covered share, rendered here, independently of the library:
//!
//! - the peg's rectangle at a random pose (this file's own generator), each taxel square
//!   clipped by the rectangle's four half-planes (Sutherland–Hodgman) and its covered
//!   area taken by the shoelace formula;
//! - the level b + (f − b)·share, b and f drawn per frame (b in [8, 24], f in
//!   [150, 240]), plus, in the noisy sets, Gaussian noise of σ = 1.5 % of f, rounded to
//!   8 bits (0…255);
//! - the bits thresholded at (b + f)/2, as a calibrated comparator would; the pose code
//!   finds the response (b and f) from the levels itself;
//! - the truth: the pose's angle, and the centroid of the rectangle clipped to the pad
//!   (the same clipping routine, by the pad's four half-planes).
//!
//! Both pegs (6.35 × 76.2, always clipped; 4 × 40, clipped or not), 250 random poses
//! each, centres uniform over the pad inset by 8 mm and 10 mm, the clipped contact at
//! least 5 widths² (as in `tactile_pose_accuracy`). The table is printed with
//! `cargo test --test integration -- tactile_grey_pose:: --nocapture`; the binary
//! pose of the same frames (grey fit off) is printed beside it.

use reorient::tactile::grey_pose::GreyConfig;
use reorient::tactile::line_fit::axis_angle_difference;
use reorient::tactile::{
    ContactImage, PAD_PITCH_MM, PAD_SIZE_MM, PAD_TAXELS, PoseConfig, PoseSource, estimate_pose,
};

const FRAMES_PER_PEG: usize = 250;
const MIN_ASPECT: f64 = 5.0;

type P = (f64, f64);

/// A small generator of its own (SplitMix64), so that no frame comes through the
/// library's code.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// A standard normal deviate (Box–Muller).
    fn gaussian(&mut self) -> f64 {
        let u = self.uniform().max(1e-300);
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Clip a polygon by the half-plane {q : (q − p)·n ≥ 0} (one Sutherland–Hodgman pass).
fn clip_half_plane(poly: &[P], p: P, n: P) -> Vec<P> {
    let side = |q: P| (q.0 - p.0) * n.0 + (q.1 - p.1) * n.1;
    let mut out = Vec::with_capacity(poly.len() + 2);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let (sa, sb) = (side(a), side(b));
        if sa >= 0.0 {
            out.push(a);
        }
        if (sa >= 0.0) != (sb >= 0.0) {
            let k = sa / (sa - sb);
            out.push((a.0 + k * (b.0 - a.0), a.1 + k * (b.1 - a.1)));
        }
    }
    out
}

/// Clip `poly` by a convex counter-clockwise polygon.
fn clip_convex(poly: &[P], by: &[P]) -> Vec<P> {
    let mut out = poly.to_vec();
    for i in 0..by.len() {
        if out.is_empty() {
            break;
        }
        let (a, b) = (by[i], by[(i + 1) % by.len()]);
        // The inward normal of a counter-clockwise edge is its direction turned left.
        out = clip_half_plane(&out, a, (-(b.1 - a.1), b.0 - a.0));
    }
    out
}

/// Area and centroid by the shoelace formulas.
fn shoelace(poly: &[P]) -> (f64, P) {
    let (mut twice, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let cross = a.0 * b.1 - b.0 * a.1;
        twice += cross;
        cx += (a.0 + b.0) * cross;
        cy += (a.1 + b.1) * cross;
    }
    if twice.abs() < 1e-15 {
        return (0.0, (0.0, 0.0));
    }
    (0.5 * twice.abs(), (cx / (3.0 * twice), cy / (3.0 * twice)))
}

fn square(x0: f64, y0: f64, side: f64) -> [P; 4] {
    [
        (x0, y0),
        (x0 + side, y0),
        (x0 + side, y0 + side),
        (x0, y0 + side),
    ]
}

struct Frame {
    image: ContactImage,
    angle: f64,
    centroid: P,
    clipped: bool,
}

/// The peg's rectangle (counter-clockwise) at `centre`, `angle`.
fn rectangle(width: f64, length: f64, centre: P, angle: f64) -> [P; 4] {
    let (s, c) = angle.sin_cos();
    let corner = |t: f64, u: f64| (centre.0 + t * c - u * s, centre.1 + t * s + u * c);
    let (hl, hw) = (0.5 * length, 0.5 * width);
    [
        corner(-hl, -hw),
        corner(hl, -hw),
        corner(hl, hw),
        corner(-hl, hw),
    ]
}

/// Each taxel's share covered by the rectangle, row-major.
fn shares(rect: &[P; 4]) -> Vec<f64> {
    let p = PAD_PITCH_MM;
    (0..PAD_TAXELS * PAD_TAXELS)
        .map(|k| {
            let (r, c) = (k / PAD_TAXELS, k % PAD_TAXELS);
            let taxel = square(c as f64 * p, r as f64 * p, p);
            shoelace(&clip_convex(&taxel, rect)).0 / (p * p)
        })
        .collect()
}

/// Random frames of one peg (see the module text); `noise` is σ as a share of f.
fn frames(width: f64, length: f64, inset: f64, noise: f64, seed: u64) -> Vec<Frame> {
    let mut rng = Rng(seed);
    let pad = square(0.0, 0.0, PAD_SIZE_MM);
    let mut out = Vec::new();
    while out.len() < FRAMES_PER_PEG {
        let angle = rng.range(-0.5, 0.5) * std::f64::consts::PI;
        let centre = (
            rng.range(inset, PAD_SIZE_MM - inset),
            rng.range(inset, PAD_SIZE_MM - inset),
        );
        let (background, full) = (rng.range(8.0, 24.0), rng.range(150.0, 240.0));
        let rect = rectangle(width, length, centre, angle);
        let (area, centroid) = shoelace(&clip_convex(&rect, &pad));
        if area < MIN_ASPECT * width * width {
            continue;
        }
        let clipped = rect
            .iter()
            .any(|&(x, y)| !(0.0..=PAD_SIZE_MM).contains(&x) || !(0.0..=PAD_SIZE_MM).contains(&y));
        let levels = shares(&rect)
            .iter()
            .map(|share| {
                let level =
                    background + (full - background) * share + noise * full * rng.gaussian();
                level.round().clamp(0.0, 255.0) as u8
            })
            .collect();
        let threshold = (0.5 * (background + full)).round() as u8;
        let image = ContactImage::from_raw(levels, threshold).expect("44×44 levels");
        out.push(Frame {
            image,
            angle,
            centroid,
            clipped,
        });
    }
    out
}

#[derive(Default)]
struct Errors {
    angle_deg: Vec<f64>,
    centroid_taxels: Vec<f64>,
    grey_frames: usize,
    failures: usize,
}

impl Errors {
    fn rms(v: &[f64]) -> f64 {
        (v.iter().map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt()
    }
    fn worst(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m: f64, e| m.max(e.abs()))
    }
}

fn evaluate<'a>(frames: impl Iterator<Item = &'a Frame>, config: &PoseConfig) -> Errors {
    let mut errors = Errors::default();
    for frame in frames {
        match estimate_pose(&frame.image, config) {
            Ok(pose) => {
                errors.grey_frames += usize::from(pose.source == PoseSource::Grey);
                errors
                    .angle_deg
                    .push(axis_angle_difference(pose.axis_angle, frame.angle).to_degrees());
                let (dx, dy) = (
                    pose.centre_of_pressure.x - frame.centroid.0,
                    pose.centre_of_pressure.y - frame.centroid.1,
                );
                errors
                    .centroid_taxels
                    .push((dx * dx + dy * dy).sqrt() / PAD_PITCH_MM);
            }
            Err(_) => errors.failures += 1,
        }
    }
    errors
}

#[test]
fn the_clipping_renderer_agrees_with_closed_forms() {
    // A unit square clipped by a half-plane through its centre at any angle: ½.
    let unit = square(0.0, 0.0, 1.0);
    for deg in [0.0f64, 17.0, 45.0, 71.0, 90.0] {
        let n = (deg.to_radians().cos(), deg.to_radians().sin());
        let half = shoelace(&clip_half_plane(&unit, (0.5, 0.5), n)).0;
        assert!((half - 0.5).abs() < 1e-12, "{deg}: {half}");
    }
    // A corner cut: the half-plane x + y ≥ 1.5 leaves a triangle of area 1/8.
    let corner = shoelace(&clip_half_plane(&unit, (1.0, 0.5), (1.0, 1.0))).0;
    assert!((corner - 0.125).abs() < 1e-12, "{corner}");
    // An axis-aligned 2 × 1 rectangle over taxel-sized squares: the overlap lengths.
    let rect = rectangle(1.0, 2.0, (1.0, 0.5), 0.0);
    let piece = shoelace(&clip_convex(&square(1.5, 0.25, 1.0), &rect));
    assert!((piece.0 - 0.5 * 0.75).abs() < 1e-12, "{piece:?}");
    assert!((piece.1.0 - 1.75).abs() < 1e-12 && (piece.1.1 - 0.625).abs() < 1e-12);
    // The shares of a rotated peg's rectangle sum to its area clipped to the pad.
    let rect = rectangle(6.35, 76.2, (20.0, 31.0), 0.37);
    let total: f64 = shares(&rect).iter().sum::<f64>() * PAD_PITCH_MM * PAD_PITCH_MM;
    let clipped = shoelace(&clip_convex(&rect, &square(0.0, 0.0, PAD_SIZE_MM))).0;
    assert!((total - clipped).abs() < 1e-9, "{total} {clipped}");
    assert!(clipped < 6.35 * 76.2 - 1.0);
}

/// Which frames of a set a row takes.
type Subset = fn(&Frame) -> bool;

/// One row of the table: (peg, noise, subset) → errors of the grey and binary paths.
struct Row {
    label: String,
    grey: Errors,
    binary: Errors,
}

#[test]
fn grey_levels_place_the_edges_inside_the_taxels() {
    let grey = PoseConfig::default();
    let binary = PoseConfig {
        grey: None,
        ..PoseConfig::default()
    };
    assert_eq!(grey.grey, Some(GreyConfig::default()));
    let mut rows = Vec::new();
    for (name, width, length, inset, seed) in [
        ("6.35x76.2", 6.35, 76.2, 8.0, 0x6350_u64),
        ("4x40", 4.0, 40.0, 10.0, 0x4040),
    ] {
        for (noise_name, noise) in [("clean", 0.0), ("noise 1.5 %", 0.015)] {
            let set = frames(width, length, inset, noise, seed);
            let subsets: [(&str, Subset); 3] = [
                ("all", |_| true),
                ("clipped", |f| f.clipped),
                ("unclipped", |f| !f.clipped),
            ];
            for (subset, keep) in subsets {
                let count = set.iter().filter(|f| keep(f)).count();
                if count == 0 {
                    continue;
                }
                rows.push(Row {
                    label: format!("{name} | {noise_name} | {subset} ({count})"),
                    grey: evaluate(set.iter().filter(|f| keep(f)), &grey),
                    binary: evaluate(set.iter().filter(|f| keep(f)), &binary),
                });
            }
        }
    }
    println!(
        "| peg | frames | subset | grey frames | grey RMS ° | grey worst ° | grey centroid RMS | binary RMS ° | binary centroid RMS |"
    );
    println!("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    for row in &rows {
        let (g, b) = (&row.grey, &row.binary);
        println!(
            "| {} | {} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} |",
            row.label,
            g.grey_frames,
            Errors::rms(&g.angle_deg),
            Errors::worst(&g.angle_deg),
            Errors::rms(&g.centroid_taxels),
            Errors::rms(&b.angle_deg),
            Errors::rms(&b.centroid_taxels),
        );
    }
    // The figures reached, each asserted with a margin of about 20 % over the
    // measurement (clean: 0.0018° and 0.0019 taxel at worst over the rows; noisy:
    // 0.0154° and 0.0077 taxel), far inside the targets (0.03° clean, 0.08°
    // noisy, 0.02 taxel clean); every frame takes the grey path, and it beats the
    // binary path's angle and centroid in every row.
    for row in &rows {
        let (g, b) = (&row.grey, &row.binary);
        let clean = row.label.contains("clean");
        assert_eq!(g.failures, 0, "{}", row.label);
        assert_eq!(g.grey_frames, g.angle_deg.len(), "{}", row.label);
        let rms = Errors::rms(&g.angle_deg);
        let centroid = Errors::rms(&g.centroid_taxels);
        let (angle_limit, centroid_limit) = if clean {
            (0.0022, 0.0025)
        } else {
            (0.019, 0.0095)
        };
        assert!(rms <= angle_limit, "{}: angle {rms:.4}° RMS", row.label);
        assert!(
            centroid <= centroid_limit,
            "{}: centroid {centroid:.4} taxel RMS",
            row.label
        );
        assert!(rms < Errors::rms(&b.angle_deg), "{}", row.label);
        assert!(centroid < Errors::rms(&b.centroid_taxels), "{}", row.label);
    }
}

/// `reorient pose` on a raw PGM (binary P5, this file's renderer) takes the grey path and
/// says so; `--binary` forces the bits. The angle is checked at the accuracy rows'
/// clean limits (0.0022° grey; 0.5° binary, a loose bound for one frame).
#[test]
fn the_pose_command_takes_the_grey_path_on_raw_images() {
    let dir = tempfile::tempdir().expect("temp dir");
    let frame = &frames(4.0, 40.0, 10.0, 0.0, 0x9A11)[0];
    let raw = frame.image.raw().expect("levels");
    let mut pgm = format!("P5\n{PAD_TAXELS} {PAD_TAXELS}\n255\n").into_bytes();
    pgm.extend_from_slice(raw);
    let path = dir.path().join("grey.pgm");
    std::fs::write(&path, pgm).expect("write pgm");
    let file = path.to_str().expect("utf-8 path");
    for (flag, source, limit) in [
        (None, "grey", 0.0022),
        (Some("--binary"), "edge_model", 0.5),
    ] {
        let mut args = vec!["pose", file, "--json"];
        args.extend(flag);
        let doc = crate::common::reorient_json(args.as_slice());
        let record = &doc.as_array().expect("an array")[0];
        assert_eq!(record["source"], source, "{record}");
        let angle = record["angle_deg"].as_f64().expect("an angle");
        let err = axis_angle_difference(angle.to_radians(), frame.angle).to_degrees();
        assert!(err.abs() <= limit, "{flag:?}: {err}° ({record})");
    }
}

/// Through the sensor crate's array model in raw mode with its default parameters (8 %
/// taxel-to-taxel gain spread, 5 mV read noise, the seed's creep law), the peg pressed
/// at 10 psi and read 10 s after loading: the levels are not linear in the covered share
/// (the force–resistance curve is a power law of the taxel's mean pressure, the gains
/// differ), and no calibration gives the response, so the frame's own linear response is
/// an approximation. The rows are printed beside the binary path's; the assertions are
/// on what is reached (see docs/tactile.md): at least 90 % of the frames take the grey
/// path, and it beats the binary path.
#[test]
fn through_the_array_model_in_raw_mode() {
    use reorient::tactile::calibration::threshold::otsu_threshold;
    use reorient_sensor::array::{
        ArrayModel, ArrayParams, ContactRegion, Polygon, TEN_PSI_KPA, TaxelLayout,
        load_for_pressure_n,
    };
    let grey = PoseConfig::default();
    let binary = PoseConfig {
        grey: None,
        ..PoseConfig::default()
    };
    println!(
        "| peg | frames | grey frames | grey RMS ° | grey centroid RMS | binary RMS ° | binary centroid RMS |"
    );
    println!("| --- | ---: | ---: | ---: | ---: | ---: | ---: |");
    // The limits: the RMS reached (angle 0.0418° and 0.0910°, centroid 0.0418 and
    // 0.0547 taxel) plus about 20 %.
    for (name, width, length, inset, seed, angle_limit, centroid_limit) in [
        ("6.35x76.2", 6.35, 76.2, 8.0, 0x6350_u64, 0.050, 0.050),
        ("4x40", 4.0, 40.0, 10.0, 0x4040, 0.110, 0.066),
    ] {
        // Poses drawn the way `frames` draws them; the array model renders the levels.
        let mut rng = Rng(seed);
        let layout = TaxelLayout::default();
        let (mut g_angle, mut g_centroid, mut b_angle, mut b_centroid) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut grey_frames = 0;
        let mut drawn = 0;
        while drawn < FRAMES_PER_PEG {
            let angle = rng.range(-0.5, 0.5) * std::f64::consts::PI;
            let centre = (
                rng.range(inset, PAD_SIZE_MM - inset),
                rng.range(inset, PAD_SIZE_MM - inset),
            );
            let rect = rectangle(width, length, centre, angle);
            let (area, centroid) = shoelace(&clip_convex(&rect, &square(0.0, 0.0, PAD_SIZE_MM)));
            if area < MIN_ASPECT * width * width {
                continue;
            }
            drawn += 1;
            let params = ArrayParams {
                seed: rng.next(),
                ..ArrayParams::default()
            };
            let mut model = ArrayModel::new(layout, params).expect("default array");
            let polygon =
                Polygon::new(rect.iter().map(|&(x, y)| [x, y]).collect()).expect("a rectangle");
            let region = ContactRegion::new(polygon, load_for_pressure_n(TEN_PSI_KPA, area))
                .expect("a finite load");
            model
                .sense(0.0, std::slice::from_ref(&region))
                .expect("t = 0");
            let sensed = model.sense(10.0, &[region]).expect("t = 10 s");
            let levels: Vec<u8> = (0..PAD_TAXELS * PAD_TAXELS)
                .map(|k| sensed.adc_level(k))
                .collect();
            let threshold = otsu_threshold(&[levels.as_slice()], 1).expect("contact");
            let image = ContactImage::from_raw(levels, threshold).expect("44×44");
            for (config, angles, centroids) in [
                (&grey, &mut g_angle, &mut g_centroid),
                (&binary, &mut b_angle, &mut b_centroid),
            ] {
                let Ok(pose) = estimate_pose(&image, config) else {
                    continue;
                };
                grey_frames += usize::from(pose.source == PoseSource::Grey);
                angles.push(axis_angle_difference(pose.axis_angle, angle).to_degrees());
                let (dx, dy) = (
                    pose.centre_of_pressure.x - centroid.0,
                    pose.centre_of_pressure.y - centroid.1,
                );
                centroids.push((dx * dx + dy * dy).sqrt() / PAD_PITCH_MM);
            }
        }
        println!(
            "| {name} | {drawn} | {grey_frames} | {:.4} | {:.4} | {:.4} | {:.4} |",
            Errors::rms(&g_angle),
            Errors::rms(&g_centroid),
            Errors::rms(&b_angle),
            Errors::rms(&b_centroid),
        );
        assert_eq!(g_angle.len(), drawn, "{name}: every frame has a pose");
        assert!(
            grey_frames * 10 >= drawn * 9,
            "{name}: {grey_frames} grey of {drawn}"
        );
        let (ga, gc) = (Errors::rms(&g_angle), Errors::rms(&g_centroid));
        assert!(
            ga <= angle_limit && gc <= centroid_limit,
            "{name}: {ga}° {gc}"
        );
        assert!(
            ga < Errors::rms(&b_angle) && gc < Errors::rms(&b_centroid),
            "{name}"
        );
    }
}
