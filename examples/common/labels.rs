//! Text on pictures, shared by the report's plots and the filter sheet:
//! the bundled font, labels drawn into an RGBA image, and label placement
//! that keeps labels from overlapping. tests/plot_labels.rs tests it.
#![allow(dead_code)]

use plotters::prelude::*;
use texrast::Image;

/// The font labels are drawn with (DejaVu Sans, see assets/fonts/).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the bundled font as plotters' "sans-serif" (idempotent).
pub fn register_font() -> Result<(), String> {
    plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT)
        .map_err(|_| "the bundled font assets/fonts/DejaVuSans.ttf is not a valid font".to_string())
}

/// A pixel box `(x, y, w, h)`, top-left corner and size.
pub type LabelBox = (i32, i32, i32, i32);

fn overlaps(a: LabelBox, b: LabelBox) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}

/// Where to put each label of `sizes[i]` (w, h) next to its point
/// `points[i]` (pixels) so that no two labels overlap and no label covers
/// a point (a marker of `marker` pixels radius): the first free spot of a
/// ring of candidates around the point, growing outwards. Returns each
/// label's box; in a crowd too dense for every candidate, the candidate
/// that overlaps fewest placed labels.
pub fn place_labels(points: &[(i32, i32)], sizes: &[(i32, i32)], marker: i32) -> Vec<LabelBox> {
    let mut placed: Vec<LabelBox> = Vec::with_capacity(points.len());
    let markers: Vec<LabelBox> = points.iter().map(|&(x, y)| (x - marker, y - marker, 2 * marker, 2 * marker)).collect();
    for (&(x, y), &(w, h)) in points.iter().zip(sizes) {
        let gap = marker + 2;
        let mut candidates = Vec::new();
        for step in 0..6 {
            let dy = step * h;
            // Right then left of the point, above then below, further out each step.
            candidates.push((x + gap, y - h - gap / 2 - dy, w, h));
            candidates.push((x + gap, y + gap / 2 + dy, w, h));
            candidates.push((x - gap - w, y - h - gap / 2 - dy, w, h));
            candidates.push((x - gap - w, y + gap / 2 + dy, w, h));
        }
        let clashes = |b: LabelBox| {
            placed.iter().filter(|&&p| overlaps(p, b)).count() + markers.iter().filter(|&&m| overlaps(m, b)).count()
        };
        let best = candidates.iter().copied().min_by_key(|&b| clashes(b)).unwrap_or((x + gap, y, w, h));
        placed.push(best);
    }
    placed
}

/// `image` with each `(x, y, text)` drawn at pixel `(x, y)` (top-left of
/// the text) in black on a white box, `size` pixels high.
pub fn draw_labels(image: &Image, labels: &[(i32, i32, String)], size: u32) -> Result<Image, String> {
    register_font()?;
    let (w, h) = (image.width(), image.height());
    let mut rgb: Vec<u8> = image.as_bytes().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let font = ("sans-serif", size).into_font().color(&BLACK);
        for (x, y, text) in labels {
            let (tw, th) = root.estimate_text_size(text, &font).map_err(|e| format!("label {text}: {e}"))?;
            let pad = 3;
            root.draw(&Rectangle::new(
                [(*x, *y), (*x + tw as i32 + 2 * pad, *y + th as i32 + 2 * pad)],
                WHITE.filled(),
            ))
            .map_err(|e| format!("label {text}: {e}"))?;
            root.draw(&Text::new(text.clone(), (*x + pad, *y + pad), font.clone())).map_err(|e| format!("label {text}: {e}"))?;
        }
        root.present().map_err(|e| format!("labels: {e}"))?;
    }
    let mut out = image.clone();
    for (dst, src) in out.as_bytes_mut().chunks_exact_mut(4).zip(rgb.chunks_exact(3)) {
        dst[..3].copy_from_slice(src);
    }
    Ok(out)
}
