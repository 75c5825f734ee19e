//! Reading contact images from PBM, PGM and PNG files (the file half of `reorient pose`).
//!
//! Row 0 of the image is pad row 0, column 0 pad column 0. In a PBM a 1 bit (black) is
//! contact. A PGM or PNG whose pixels take at most two values, 0 and one other, is a bit
//! image (non-zero is contact); any other is a raw image whose grey level is the taxel's
//! raw level, thresholded at the given level or, by default, at Otsu's level
//! (imageproc's `otsu_level`, Otsu 1979). Colour images are converted to luma.
//!
//! This is the library's entry point for image files (`reorient pose` and the fuzz target
//! `contact_file` call it); it never panics on any bytes and allocates at most 1 MiB for
//! the pixels (the size is checked from the header before decoding).

use std::io::Cursor;

use image::{DynamicImage, ImageFormat, ImageReader, Limits};
use imageproc::contrast::otsu_level;

use super::image::{ContactImage, ImageError, PAD_TAXELS};

/// Why bytes are not a usable contact image.
#[derive(Debug, thiserror::Error)]
pub enum ImageFileError {
    /// The header could not be read.
    #[error("cannot read the image header: {0}")]
    Header(String),
    /// Not a format this reader takes.
    #[error("not a PBM, PGM or PNG image (unrecognised header)")]
    Unrecognised,
    /// A format this reader does not take.
    #[error("a {0} image: expected PBM, PGM or PNG")]
    Format(String),
    /// The size could not be read.
    #[error("cannot read the image size: {0}")]
    Size(String),
    /// Not 44×44.
    #[error("the image is {width}×{height}; a tactile frame is 44×44")]
    Dimensions { width: u32, height: u32 },
    /// The pixel data failed to decode.
    #[error("the image data is corrupt: {0}")]
    Corrupt(String),
    /// The pixels do not make a contact image.
    #[error(transparent)]
    Image(#[from] ImageError),
}

type Result<T> = std::result::Result<T, ImageFileError>;

/// How a raw (grey-level) image is thresholded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RawThreshold {
    /// Contact at or above this level.
    Level(u8),
    /// Contact above Otsu's level of the frame.
    Otsu,
}

/// A decoded frame and what kind of file it was.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodedFrame {
    pub image: ContactImage,
    /// The threshold applied, for a raw image.
    pub raw_threshold: Option<u8>,
}

/// Decode a 44×44 contact image from the bytes of a PBM, PGM or PNG file.
pub fn decode_contact_image(bytes: &[u8], threshold: RawThreshold) -> Result<DecodedFrame> {
    let header = |e: std::io::Error| ImageFileError::Header(e.to_string());
    let reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(header)?;
    let Some(format) = reader.format() else {
        return Err(ImageFileError::Unrecognised);
    };
    if !matches!(format, ImageFormat::Pnm | ImageFormat::Png) {
        return Err(ImageFileError::Format(format!("{format:?}")));
    }
    let (width, height) = reader
        .into_dimensions()
        .map_err(|e| ImageFileError::Size(e.to_string()))?;
    if (width, height) != (PAD_TAXELS as u32, PAD_TAXELS as u32) {
        return Err(ImageFileError::Dimensions { width, height });
    }
    let mut reader = ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(header)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(PAD_TAXELS as u32);
    limits.max_image_height = Some(PAD_TAXELS as u32);
    limits.max_alloc = Some(1 << 20);
    reader.limits(limits);
    let decoded = reader
        .decode()
        .map_err(|e| ImageFileError::Corrupt(e.to_string()))?;
    let is_pbm = bytes.starts_with(b"P1") || bytes.starts_with(b"P4");
    frame_from_pixels(&decoded, is_pbm, threshold)
}

fn frame_from_pixels(
    decoded: &DynamicImage,
    is_pbm: bool,
    threshold: RawThreshold,
) -> Result<DecodedFrame> {
    let luma = decoded.to_luma8();
    let levels = luma.as_raw().clone();
    if is_pbm {
        // The decoder maps a 1 bit (black) to luma 0.
        let bits = levels.iter().map(|&l| l == 0).collect();
        return Ok(DecodedFrame {
            image: ContactImage::from_bits(bits)?,
            raw_threshold: None,
        });
    }
    let mut distinct: Vec<u8> = levels.iter().copied().filter(|&l| l != 0).collect();
    distinct.sort_unstable();
    distinct.dedup();
    if distinct.len() <= 1 {
        let bits = levels.iter().map(|&l| l != 0).collect();
        return Ok(DecodedFrame {
            image: ContactImage::from_bits(bits)?,
            raw_threshold: None,
        });
    }
    let level = match threshold {
        RawThreshold::Level(l) => l,
        RawThreshold::Otsu => otsu_level(&luma).saturating_add(1),
    };
    Ok(DecodedFrame {
        image: ContactImage::from_raw(levels, level)?,
        raw_threshold: Some(level.max(1)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn pbm_with(contact: impl Fn(usize, usize) -> bool) -> Vec<u8> {
        let mut text = String::from("P1\n44 44\n");
        for r in 0..44 {
            let row: Vec<&str> = (0..44)
                .map(|c| if contact(r, c) { "1" } else { "0" })
                .collect();
            text.push_str(&row.join(" "));
            text.push('\n');
        }
        text.into_bytes()
    }

    #[test]
    fn pbm_black_is_contact_and_rows_are_pad_rows() {
        let frame =
            decode_contact_image(&pbm_with(|r, c| r == 3 && c == 40), RawThreshold::Otsu).unwrap();
        assert!(frame.image.is_contact(3, 40));
        assert_eq!(frame.image.contact_count(), 1);
        assert_eq!(frame.raw_threshold, None);
    }

    #[test]
    fn pgm_bit_and_raw_images() {
        let mut bit = b"P5\n44 44\n255\n".to_vec();
        bit.extend((0..1936).map(|k| if k == 50 { 255u8 } else { 0 }));
        let frame = decode_contact_image(&bit, RawThreshold::Otsu).unwrap();
        assert!(frame.image.is_contact(1, 6) && frame.image.contact_count() == 1);
        let mut raw = b"P5\n44 44\n255\n".to_vec();
        raw.extend((0..1936).map(|k| if k % 44 < 10 { 200u8 } else { 10 }));
        let frame = decode_contact_image(&raw, RawThreshold::Otsu).unwrap();
        assert_eq!(frame.image.contact_count(), 440);
        assert!(frame.image.raw().is_some() && frame.raw_threshold.is_some());
        let frame = decode_contact_image(&raw, RawThreshold::Level(5)).unwrap();
        assert_eq!(frame.image.contact_count(), 1936);
    }

    #[test]
    fn wrong_size_and_garbage_are_errors() {
        let small = b"P1\n2 2\n1 0\n0 1\n";
        let err = decode_contact_image(small, RawThreshold::Otsu).unwrap_err();
        assert!(err.to_string().contains("2×2"), "{err}");
        assert!(decode_contact_image(b"hello", RawThreshold::Otsu).is_err());
        let mut truncated = pbm_with(|_, _| true);
        truncated.truncate(100);
        assert!(decode_contact_image(&truncated, RawThreshold::Otsu).is_err());
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
            let _ = decode_contact_image(&bytes, RawThreshold::Otsu);
        }

        #[test]
        fn corrupted_headers_never_panic(
            tail in proptest::collection::vec(any::<u8>(), 0..2500),
            kind in 0usize..5,
        ) {
            let magic: &[u8] = [&b"P1\n44 44\n"[..], b"P4\n44 44\n", b"P5\n44 44\n255\n", b"P2\n44 44\n7\n", b"\x89PNG\r\n\x1a\n"][kind];
            let mut bytes = magic.to_vec();
            bytes.extend(tail);
            let _ = decode_contact_image(&bytes, RawThreshold::Otsu);
        }
    }
}
