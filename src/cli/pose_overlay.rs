//! The `--overlay` picture of `reorient pose`: the frame enlarged, contact taxels grey,
//! the fitted footprint's sides in blue, the Hough sides in green, the axis in red and
//! the centre of pressure as a red cross.

use std::path::Path;

use anyhow::Result;
use image::{Rgb, RgbImage};
use imageproc::drawing::{draw_cross_mut, draw_filled_rect_mut, draw_line_segment_mut};
use imageproc::rect::Rect;
use reorient::geometry::Vec2;
use reorient::tactile::{ContactImage, ContactPose, PAD_PITCH_MM, PAD_SIZE_MM, PAD_TAXELS};

/// Pixels per taxel.
const SCALE: u32 = 10;

pub fn write_overlay(path: &Path, image: &ContactImage, pose: Option<&ContactPose>) -> Result<()> {
    let side = PAD_TAXELS as u32 * SCALE;
    let mut canvas = RgbImage::from_pixel(side, side, Rgb([24, 24, 24]));
    for r in 0..PAD_TAXELS {
        for c in 0..PAD_TAXELS {
            if image.is_contact(r as isize, c as isize) {
                let rect = Rect::at((c as u32 * SCALE) as i32, (r as u32 * SCALE) as i32)
                    .of_size(SCALE - 1, SCALE - 1);
                draw_filled_rect_mut(&mut canvas, rect, Rgb([150, 150, 150]));
            }
        }
    }
    if let Some(pose) = pose {
        draw_pose(&mut canvas, pose);
    }
    canvas.save(path)?;
    Ok(())
}

fn draw_pose(canvas: &mut RgbImage, pose: &ContactPose) {
    let px = |p: Vec2| -> (f32, f32) {
        let k = SCALE as f64 / PAD_PITCH_MM;
        ((p.x * k) as f32, (p.y * k) as f32)
    };
    let reach = PAD_SIZE_MM * std::f64::consts::SQRT_2;
    if let Some(sides) = &pose.sides {
        for side in &sides.sides {
            let d = Vec2::new(side.fit.direction.cos(), side.fit.direction.sin()) * reach;
            let c = side.fit.centroid;
            draw_line_segment_mut(canvas, px(c - d), px(c + d), Rgb([60, 200, 60]));
        }
    }
    if let Some(f) = pose.footprint {
        let polygon = f.polygon();
        for i in 0..polygon.len() {
            let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            draw_line_segment_mut(canvas, px(a), px(b), Rgb([80, 140, 255]));
        }
    }
    let axis = Vec2::new(pose.axis_angle.cos(), pose.axis_angle.sin()) * reach;
    let c = pose.centre_of_pressure;
    draw_line_segment_mut(canvas, px(c - axis), px(c + axis), Rgb([230, 60, 60]));
    let (x, y) = px(c);
    draw_cross_mut(canvas, Rgb([255, 40, 40]), x as i32, y as i32);
}
