//! Elliptical weighted average (Heckbert 1989; pbrt-v4 `MIPMap::EWA`).
//!
//! The pixel's footprint is the ellipse `J p, |p| <= 1` in texel space (one
//! pixel radius), found here from J's singular values and vectors rather
//! than pbrt's raw derivative pair, so the minor axis is the true one. Steps:
//! 1. `sigma2` is widened to at least `sigma1 / max_anisotropy` (16), so the
//!    eccentricity is bounded and so is the texel count.
//! 2. The level comes from the minor axis, `log2(sigma2) + bias`, and the
//!    result blends the two nearest levels by its fraction (as pbrt).
//! 3. In a level, the ellipse's covariance `S Sigma0 S` (S scales level-0
//!    texels to the level's) gets `+ I`: pbrt's `A + 1, C + 1`, a one-texel
//!    reconstruction term that keeps at least a texel under the filter.
//! 4. Each texel centre inside (`r^2 < 1`) weighs
//!    `exp(-alpha r^2) - exp(-alpha)`, alpha = 2, which is zero at the edge;
//!    the sum is normalised by the weights.
//!
//! Rows are walked over the ellipse's exact span per row, so the texels read
//! are the ellipse's area plus one per row. Texel budget: in any level the
//! radii are capped at 2 (minor) and 32 (major) level texels before the
//! `+ I` (a footprint only exceeds that at the last level, or through a
//! negative bias or `max_lod`), so one level reads at most
//! `pi * sqrt(5) * sqrt(1025) + 66 < 292` texels and a sample, two levels,
//! at most [`EWA_TEXEL_BUDGET`]. Without bias the coarser level is about a
//! quarter of that, so typical samples read well under 400.
//! Magnification (`lambda <= 0` under the LOD model) is bilinear, as the
//! mode table of SCENES.md says.

use super::LodParams;
use super::SampleKernel;
use super::texels::{LevelField, Slopes};
use crate::texture::Level;
use super::lod::UvDerivatives;
use super::texels::Texels;
use super::wrap::{WrapAxis, floor_i64};
use crate::texture::TexelDecode;
use glam::{DVec2, Vec2, Vec4};
use std::sync::LazyLock;

/// The Gaussian's falloff, alpha in `exp(-alpha r^2)` (pbrt-v4 uses 2).
pub const EWA_ALPHA: f64 = 2.0;
/// The most texels one EWA sample reads (see module docs).
pub const EWA_TEXEL_BUDGET: usize = 584;
const TABLE_SIZE: usize = 256;

/// `exp(-alpha r^2) - exp(-alpha)` at `r^2 = k / (TABLE_SIZE - 1)`.
static WEIGHTS: LazyLock<[f32; TABLE_SIZE + 1]> = LazyLock::new(|| {
    std::array::from_fn(|k| {
        let r2 = (k as f64 / (TABLE_SIZE - 1) as f64).min(1.0);
        ((-EWA_ALPHA * r2).exp() - (-EWA_ALPHA).exp()) as f32
    })
});

/// The EWA weight at squared radius `r2` in `[0, 1)`, exact formula.
pub fn ewa_weight(r2: f64) -> f64 {
    if r2 < 1.0 { (-EWA_ALPHA * r2).exp() - (-EWA_ALPHA).exp() } else { 0.0 }
}

/// The level-0 ellipse of one sample after the eccentricity clamp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    /// Unit major-axis direction in texel space.
    pub major_dir: DVec2,
    /// Major radius in level-0 texels.
    pub major: f64,
    /// Minor radius in level-0 texels, at least `major / max_aniso`.
    pub minor: f64,
}

impl Ellipse {
    /// The ellipse of `d` on a texture of `size` texels (None when it is degenerate).
    pub fn new(d: &UvDerivatives, size: Vec2, max_aniso: f64) -> Option<Self> {
        let j = d.to_texels(size);
        let f = j.footprint(super::LodModel::Exact);
        let (major, minor) = (f.rho_max as f64, f.rho_min as f64);
        if !(major > 0.0) || !major.is_finite() {
            return None;
        }
        let dir = f.major.as_dvec2() / major;
        let dir = if dir.is_finite() && dir.length_squared() > 0.0 { dir.normalize() } else { DVec2::X };
        Some(Self { major_dir: dir, major, minor: minor.max(major / max_aniso) })
    }

    /// The covariance in the texels of a level whose sides are `scale`
    /// times level 0's, capped to `MAX_LEVEL_MINOR` and
    /// `MAX_LEVEL_MAJOR` radii, with the one-texel reconstruction term
    /// added: `[xx, xy, yy]`.
    pub fn level_covariance(&self, scale: DVec2) -> [f64; 3] {
        let (u, v) = (self.major_dir, self.major_dir.perp());
        let (a2, b2) = (self.major * self.major, self.minor * self.minor);
        let mut xx = (a2 * u.x * u.x + b2 * v.x * v.x) * scale.x * scale.x;
        let mut xy = (a2 * u.x * u.y + b2 * v.x * v.y) * scale.x * scale.y;
        let mut yy = (a2 * u.y * u.y + b2 * v.y * v.y) * scale.y * scale.y;
        // Radii in this level's texels: eigenvalues of the covariance. A
        // level finer than the footprint asks for (negative bias, max_lod,
        // a non-square level) would otherwise read without bound.
        let half_tr = 0.5 * (xx + yy);
        let disc = (0.5 * (xx - yy)).hypot(xy);
        let (mut l1, l2) = (half_tr + disc, (half_tr - disc).max(0.0));
        if l2 > MAX_LEVEL_MINOR * MAX_LEVEL_MINOR {
            let k = MAX_LEVEL_MINOR * MAX_LEVEL_MINOR / l2;
            (xx, xy, yy, l1) = (xx * k, xy * k, yy * k, l1 * k);
        }
        if l1 > MAX_LEVEL_MAJOR * MAX_LEVEL_MAJOR {
            // Shrink along the major eigenvector only.
            let e = DVec2::new(xy, l1 - xx);
            let e = if e.length_squared() > 0.0 { e.normalize() } else { DVec2::X };
            let cut = l1 - MAX_LEVEL_MAJOR * MAX_LEVEL_MAJOR;
            (xx, xy, yy) = (xx - cut * e.x * e.x, xy - cut * e.x * e.y, yy - cut * e.y * e.y);
        }
        [xx + 1.0, xy, yy + 1.0]
    }
}

/// The largest minor radius, in a level's texels, that one EWA level
/// reads; larger footprints (only reached through a negative bias,
/// `max_lod` or the last level) are shrunk to it.
pub const MAX_LEVEL_MINOR: f64 = 2.0;
/// The largest major radius, in a level's texels (16 x the minor cap).
pub const MAX_LEVEL_MAJOR: f64 = 32.0;

/// EWA filtering (see module docs).
pub struct EwaKernel<'a, WU, WV, D> {
    pub(crate) texels: Texels<'a, WU, WV, D>,
    pub(crate) lod: LodParams,
    pub(crate) size: Vec2,
    pub(crate) max_aniso: f32,
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> EwaKernel<'_, WU, WV, D> {
    /// The weighted sum of `texel` over level `l`'s ellipse, the weight
    /// total and the texel count (`texel(level, i, j)` is the value of
    /// texel `(i, j)`: its colour, or its height slopes).
    fn level_sum<V>(&self, l: usize, uv: Vec2, e: &Ellipse, texel: impl Fn(&Level, i32, i32) -> V) -> (V, f32, usize)
    where
        V: Copy + Default + std::ops::Add<Output = V> + std::ops::Mul<f32, Output = V>,
    {
        let t = &self.texels;
        let level = t.level(l);
        let (w, h) = (level.width() as f64, level.height() as f64);
        let scale = DVec2::new(w / self.size.x as f64, h / self.size.y as f64);
        let [sxx, sxy, syy] = e.level_covariance(scale);
        let det = sxx * syy - sxy * sxy;
        if !(det > 0.0) || !det.is_finite() {
            return (V::default(), 0.0, 0);
        }
        // Q = Sigma^-1; r^2 = A dx^2 + 2 B dx dy + C dy^2.
        let (qa, qb, qc) = (syy / det, -sxy / det, sxx / det);
        // Beyond +-2^30 texels the coordinate's own rounding step exceeds
        // the ellipse; clamp as floor_index does so rows stay short.
        let lim = super::INDEX_LIMIT as f64;
        let cx = (uv.x as f64 * w - 0.5).clamp(-lim, lim);
        let cy = (uv.y as f64 * h - 0.5).clamp(-lim, lim);
        if !cx.is_finite() || !cy.is_finite() {
            return (V::default(), 0.0, 0);
        }
        let ey = syy.sqrt();
        let table = &*WEIGHTS;
        let (mut sum, mut wsum, mut count) = (V::default(), 0.0f32, 0usize);
        let t0 = floor_i64(-(cy - ey)).saturating_neg();
        let t1 = floor_i64(cy + ey);
        for tj in t0..=t1 {
            let dy = tj as f64 - cy;
            let disc = qb * qb * dy * dy - qa * (qc * dy * dy - 1.0);
            if disc <= 0.0 {
                continue;
            }
            let half = disc.sqrt() / qa;
            let mid = cx - qb * dy / qa;
            let s0 = floor_i64(-(mid - half)).saturating_neg();
            let s1 = floor_i64(mid + half);
            for si in s0..=s1 {
                let dx = si as f64 - cx;
                let r2 = (qa * dx * dx + 2.0 * qb * dx * dy + qc * dy * dy) as f32;
                if r2 >= 1.0 {
                    continue;
                }
                let x = r2.max(0.0) * (TABLE_SIZE - 1) as f32;
                let k = x as usize;
                let wgt = table[k] + (table[k + 1] - table[k]) * (x - k as f32);
                sum = sum + texel(level, clamp_i32(si), clamp_i32(tj)) * wgt;
                wsum += wgt;
                count += 1;
            }
        }
        (sum, wsum, count)
    }

    /// One level's normalised average (bilinear if no texel centre fell inside).
    fn level_average(&self, l: usize, uv: Vec2, e: &Ellipse) -> Vec4 {
        let t = &self.texels;
        let (sum, wsum, _) = self.level_sum(l, uv, e, |level, i, j| t.fetch(level, i, j));
        if wsum > 0.0 { sum / wsum } else { t.bilinear(l, uv) }
    }

    /// [`Self::level_average`] of the height slopes: the same weights on
    /// each texel's central differences (by linearity, the slopes of the
    /// filtered height).
    fn level_slope(&self, l: usize, uv: Vec2, e: &Ellipse) -> Vec2 {
        let f = Slopes::new(&self.texels);
        let (sum, wsum, _) = self.level_sum(l, uv, e, |level, i, j| f.at_texel(level, i, j));
        if wsum > 0.0 { sum / wsum } else { f.bilinear(l, uv) }
    }

    /// The texels one sample reads (for the budget test).
    pub fn texels_read(&self, uv: Vec2, d: &UvDerivatives) -> usize {
        match self.plan(d) {
            Some((e, d0, _)) => {
                let next = (d0 + 1).min(self.texels.last_level());
                let count = |l| self.level_sum(l, uv, &e, |_, _, _| 0.0f32).2;
                count(d0) + if next != d0 { count(next) } else { 0 }
            }
            None => 4,
        }
    }

    /// The ellipse, finer level and blend fraction; None when magnified.
    fn plan(&self, d: &UvDerivatives) -> Option<(Ellipse, usize, f32)> {
        if self.lod.lambda_texels(d.to_texels(self.size)) <= 0.0 {
            return None;
        }
        let e = Ellipse::new(d, self.size, self.max_aniso as f64)?;
        let lod = self.lod.clamp(e.minor.log2() as f32 + self.lod.bias);
        let lod = lod.max(0.0).min(self.texels.last_level() as f32);
        let d0 = lod as usize;
        Some((e, d0, lod - d0 as f32))
    }
}

#[inline(always)]
fn clamp_i32(i: i64) -> i32 {
    i.clamp(i32::MIN as i64 / 2, i32::MAX as i64 / 2) as i32
}

impl<WU: WrapAxis, WV: WrapAxis, D: TexelDecode> SampleKernel for EwaKernel<'_, WU, WV, D> {
    fn sample(&self, uv: Vec2, d: &UvDerivatives) -> Vec4 {
        let Some((e, d0, f)) = self.plan(d) else {
            return self.texels.bilinear(0, uv);
        };
        let fine = self.level_average(d0, uv, &e);
        if d0 >= self.texels.last_level() || f <= 0.0 {
            return fine;
        }
        fine.lerp(self.level_average(d0 + 1, uv, &e), f)
    }

    fn slope(&self, uv: Vec2, d: &UvDerivatives) -> Vec2 {
        let Some((e, d0, f)) = self.plan(d) else {
            return Slopes::new(&self.texels).bilinear(0, uv);
        };
        let fine = self.level_slope(d0, uv, &e);
        if d0 >= self.texels.last_level() || f <= 0.0 {
            return fine;
        }
        fine.lerp(self.level_slope(d0 + 1, uv, &e), f)
    }

    fn texels_read(&self, uv: Vec2, d: &UvDerivatives) -> Option<usize> {
        Some(EwaKernel::texels_read(self, uv, d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weight_is_one_minus_e_to_minus_two_at_the_centre_and_zero_at_the_edge() {
        assert!((ewa_weight(0.0) - (1.0 - (-2.0f64).exp())).abs() < 1e-15);
        assert_eq!(ewa_weight(1.0), 0.0);
        let table = &*WEIGHTS;
        assert!(table[TABLE_SIZE - 1].abs() < 1e-7);
    }

    #[test]
    fn eccentricity_is_clamped_to_max_aniso() {
        let d = UvDerivatives::new(1.0, 0.0, 0.0, 1e-6);
        let e = Ellipse::new(&d, Vec2::splat(256.0), 16.0).unwrap();
        assert!((e.major - 256.0).abs() < 1e-3 && (e.minor - 16.0).abs() < 1e-3);
    }
}
