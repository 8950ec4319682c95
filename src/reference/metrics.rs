//! Image metrics against the ground truth (docs/scene-format.md, "Ground truth and
//! metrics"): RMSE and PSNR in 8-bit units over RGB, the largest error, a
//! difference image, and (feature `flip`) NVIDIA FLIP.
//!
//! Rendered images are RGBA8 row-major byte slices (`width * height * 4`),
//! as the renderer writes them; the truth is NOT quantised before comparing.

use super::truth::{Truth, quantize_f64};
use crate::error::{Error, Result};

/// PSNR reported for identical images (and the cap for nearly identical ones).
pub const PSNR_CAP_DB: f64 = 100.0;

/// The error of one rendered image against the truth, in 8-bit units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorStats {
    /// `sqrt(mean over W * H * 3 RGB values of (out8 - 255 truth)^2)`.
    pub rmse: f64,
    /// `20 log10(255 / rmse)`, capped at [`PSNR_CAP_DB`].
    pub psnr: f64,
    /// The largest `|out8 - 255 truth|` over all RGB values.
    pub max_abs: f64,
}

fn check_size(out_rgba8: &[u8], truth: &Truth) -> Result<()> {
    let want = truth.width() as usize * truth.height() as usize * 4;
    if out_rgba8.len() != want {
        return Err(Error::InvalidTarget(format!(
            "image has {} bytes, the {}x{} truth needs {want} (RGBA8)",
            out_rgba8.len(),
            truth.width(),
            truth.height()
        )));
    }
    Ok(())
}

/// RMSE, PSNR and max abs error of `out_rgba8` against `truth` (RGB only).
pub fn compare(out_rgba8: &[u8], truth: &Truth) -> Result<ErrorStats> {
    check_size(out_rgba8, truth)?;
    let mut sq = 0.0f64;
    let mut max_abs = 0.0f64;
    for (o, t) in out_rgba8.chunks_exact(4).zip(truth.pixels()) {
        for c in 0..3 {
            let d = o[c] as f64 - 255.0 * t[c];
            sq += d * d;
            max_abs = max_abs.max(d.abs());
        }
    }
    let n = (truth.pixels().len() * 3) as f64;
    let rmse = (sq / n).sqrt();
    Ok(ErrorStats {
        rmse,
        psnr: psnr(rmse),
        max_abs,
    })
}

/// RMSE of `out_rgba8` against `truth` in 8-bit units (see [`compare`]).
pub fn rmse(out_rgba8: &[u8], truth: &Truth) -> Result<f64> {
    Ok(compare(out_rgba8, truth)?.rmse)
}

/// PSNR in dB of an RMSE in 8-bit units: `20 log10(255 / rmse)`, capped at
/// [`PSNR_CAP_DB`] (so 0 and tiny errors give 100, never infinity).
pub fn psnr(rmse: f64) -> f64 {
    if rmse <= 0.0 || rmse.is_nan() {
        return PSNR_CAP_DB;
    }
    (20.0 * (255.0 / rmse).log10()).min(PSNR_CAP_DB)
}

/// RMSE in 8-bit units over RGB between two truths of the same size (e.g. a
/// run and a denser run, to check a truth's residual).
pub fn truth_rmse(a: &Truth, b: &Truth) -> Result<f64> {
    if (a.width(), a.height()) != (b.width(), b.height()) {
        return Err(Error::InvalidTarget(format!(
            "truths differ in size: {}x{} vs {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        )));
    }
    let sq: f64 = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .map(|(p, q)| (0..3).map(|c| (255.0 * (p[c] - q[c])).powi(2)).sum::<f64>())
        .sum();
    Ok((sq / (a.pixels().len() * 3) as f64).sqrt())
}

/// A difference image for PNGs: per RGB channel `|out8 - 255 truth| * gain`
/// rounded and clamped to 255, alpha 255, RGBA8 row-major. A gain of 8 makes
/// a one-unit error visible.
pub fn difference_image(out_rgba8: &[u8], truth: &Truth, gain: f64) -> Result<image::RgbaImage> {
    check_size(out_rgba8, truth)?;
    let data: Vec<u8> = out_rgba8
        .chunks_exact(4)
        .zip(truth.pixels())
        .flat_map(|(o, t)| {
            let d = |c: usize| quantize_f64((o[c] as f64 - 255.0 * t[c]).abs() * gain / 255.0);
            [d(0), d(1), d(2), 255]
        })
        .collect();
    image::RgbaImage::from_raw(truth.width(), truth.height(), data)
        .ok_or_else(|| Error::InvalidTarget("difference buffer does not match its size".into()))
}

/// NVIDIA FLIP (the `nv-flip` crate, Andersson et al. 2020) of a rendered
/// image against the truth.
#[cfg(feature = "flip")]
pub mod flip {
    use super::{Error, Result, Truth, check_size, quantize_f64};
    use crate::texture::linear_to_srgb;

    /// FLIP's mean error (0 = identical, 1 = maximal) and its error map.
    #[derive(Debug, Clone, PartialEq)]
    pub struct FlipResult {
        /// Mean of the per-pixel FLIP error (the paper's recommended summary).
        pub mean: f64,
        /// Per-pixel error in [0, 1], row-major.
        pub map: Vec<f32>,
    }

    /// Linear RGBA8 bytes to sRGB-encoded RGB8 bytes, as FLIP expects
    /// display values: each linear value `k / 255` is encoded with the sRGB
    /// OETF (IEC 61966-2-1) and re-quantised.
    fn srgb_rgb8(linear: impl Iterator<Item = [f64; 3]>) -> Vec<u8> {
        linear
            .flat_map(|p| p.map(|x| quantize_f64(linear_to_srgb(x.clamp(0.0, 1.0)))))
            .collect()
    }

    /// FLIP at `pixels_per_degree` (67 is FLIP's default for a 0.7 m
    /// viewing distance on a 24" 4K display). Our images are LINEAR: both
    /// the rendered image and the truth are sRGB-encoded here before FLIP
    /// sees them (the truth's f64 values encoded, then quantised to 8 bits,
    /// because the nv-flip API takes RGB8).
    pub fn flip(out_rgba8: &[u8], truth: &Truth, pixels_per_degree: f32) -> Result<FlipResult> {
        check_size(out_rgba8, truth)?;
        if !(pixels_per_degree.is_finite() && pixels_per_degree > 0.0) {
            return Err(Error::InvalidTarget(format!(
                "pixels per degree {pixels_per_degree} must be finite and > 0"
            )));
        }
        let (w, h) = (truth.width(), truth.height());
        let test = srgb_rgb8(
            out_rgba8
                .chunks_exact(4)
                .map(|o| [0, 1, 2].map(|c| o[c] as f64 / 255.0)),
        );
        let reference = srgb_rgb8(truth.pixels().iter().map(|t| [t[0], t[1], t[2]]));
        let map = nv_flip::flip(
            nv_flip::FlipImageRgb8::with_data(w, h, &reference),
            nv_flip::FlipImageRgb8::with_data(w, h, &test),
            pixels_per_degree,
        );
        let mean = nv_flip::FlipPool::from_image(&map).mean() as f64;
        Ok(FlipResult {
            mean,
            map: map.to_vec(),
        })
    }

    /// FLIP's default pixels per degree.
    pub const DEFAULT_PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;
}
