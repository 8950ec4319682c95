//! The scalar f64 reference sampler.
//!
//! Written from SCENES.md and DESIGN.md, not from the fast kernels: every
//! filter is a plain weighted sum in f64 over unquantised f32 mip levels
//! ([`LinearImage::mip_chain`]), integer indices are wrapped in i64
//! ([`wrap_index_i64`]), the singular values and axes come from closed
//! forms of `J^T J` and `J J^T`, and the EWA weight is evaluated directly
//! (no table) over a brute-force bounding box of the ellipse.
//!
//! Totality matches the fast path (see `lod.rs`): a NaN derivative makes the
//! whole Jacobian zero (magnified), an infinite one gives `lod = +inf`; a
//! NaN coordinate addresses index 0 and an infinite one index `+-2^30`,
//! with bilinear weight 0, so no output is NaN. One documented difference:
//! the Jacobian is formed in f64, so derivatives whose texel-space value
//! overflows f32 (above about 3e38 / size) stay finite here.

use super::mode::{FilterMode, LodModel};
use super::wrap::wrap_index_i64;
use super::{SamplerDesc, UvDerivatives};
use crate::texture::LinearImage;
use glam::{DVec2, DVec4};

/// Coordinates are clamped to this index magnitude before wrapping, as the
/// fast path's `INDEX_LIMIT` does.
const INDEX_LIMIT: f64 = (1u64 << 30) as f64;
/// `N = ceil(eta - 1e-3)` (SCENES.md).
const PROBE_COUNT_SLACK: f64 = 1e-3;
/// EWA's eccentricity bound (SCENES.md mode table).
const EWA_MAX_ANISO: f64 = 16.0;
/// pbrt-v4's Gaussian falloff.
const EWA_ALPHA: f64 = 2.0;

/// The Jacobian in level-0 texels per pixel, f64 (rows u, v; columns x, y).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Jac {
    dudx: f64,
    dudy: f64,
    dvdx: f64,
    dvdy: f64,
}

impl Jac {
    fn col_x(self) -> DVec2 {
        DVec2::new(self.dudx, self.dvdx)
    }
    fn col_y(self) -> DVec2 {
        DVec2::new(self.dudy, self.dvdy)
    }
    fn is_finite(self) -> bool {
        self.col_x().is_finite() && self.col_y().is_finite()
    }
    fn apply(self, p: DVec2) -> DVec2 {
        DVec2::new(self.dudx * p.x + self.dudy * p.y, self.dvdx * p.x + self.dvdy * p.y)
    }
    /// `(sigma1, sigma2, v1)`: from the eigen decomposition of
    /// `J^T J = [[p, r], [r, q]]`; `v1` at angle `atan2(2r, p - q) / 2`.
    fn svd(self) -> (f64, f64, DVec2) {
        let p = self.col_x().length_squared();
        let q = self.col_y().length_squared();
        let r = self.col_x().dot(self.col_y());
        let l1 = 0.5 * (p + q) + (0.5 * (p - q)).hypot(r);
        let s1 = l1.max(0.0).sqrt();
        let det = (self.dudx * self.dvdy - self.dudy * self.dvdx).abs();
        let s2 = if s1 > 0.0 { (det / s1).min(s1) } else { 0.0 };
        let theta = 0.5 * (2.0 * r).atan2(p - q);
        (s1, s2, DVec2::new(theta.cos(), theta.sin()))
    }
}

/// `log2(rho)` of `model` for a texel-space Jacobian (no bias, no clamp).
fn log2_rho(j: Jac, model: LodModel) -> f64 {
    if !j.is_finite() {
        return f64::INFINITY;
    }
    let rho = match model {
        LodModel::Blur => j.col_x().length().max(j.col_y().length()),
        LodModel::Sharp => j.col_x().length().min(j.col_y().length()),
        LodModel::Lockheed => {
            DVec2::new(j.dudx, j.dudy).length().max(DVec2::new(j.dvdx, j.dvdy).length())
        }
        LodModel::Exact => j.svd().0,
    };
    rho.log2()
}

/// `(floor(t) clamped to +-2^30, fract(t))`; NaN gives (0, 0), +-inf (+-2^30, 0).
fn split(t: f64) -> (i64, f64) {
    if t.is_nan() {
        return (0, 0.0);
    }
    let f = t.floor();
    let w = if t.is_finite() { t - f } else { 0.0 };
    (f.clamp(-INDEX_LIMIT, INDEX_LIMIT) as i64, w)
}

/// A scalar f64 reference implementation of every [`FilterMode`].
#[derive(Debug, Clone)]
pub struct ReferenceSampler {
    desc: SamplerDesc,
    levels: Vec<LinearImage>,
}

impl ReferenceSampler {
    /// A reference sampler over `image` (linear values) and its full,
    /// unquantised mip chain.
    pub fn new(desc: &SamplerDesc, image: &LinearImage) -> Self {
        Self { desc: *desc, levels: image.mip_chain() }
    }

    /// The settings.
    pub fn desc(&self) -> &SamplerDesc {
        &self.desc
    }

    /// The mip chain, level 0 first.
    pub fn levels(&self) -> &[LinearImage] {
        &self.levels
    }

    /// `log2(rho)` of the sampler's LOD model for derivatives `d` (level-0
    /// texels per pixel, no bias or clamp); NaN derivatives give `-inf`.
    pub fn log2_rho(&self, d: &UvDerivatives) -> f64 {
        log2_rho(self.jacobian(d), self.desc.lod_model)
    }

    /// The filtered linear RGBA value at `uv` for a pixel with derivatives `d`.
    pub fn sample(&self, uv: DVec2, d: &UvDerivatives) -> DVec4 {
        let j = self.jacobian(d);
        match self.desc.mode {
            FilterMode::Point => self.nearest(0, uv),
            FilterMode::Bilinear => self.bilinear(0, uv),
            FilterMode::MipPoint
            | FilterMode::MipBilinear
            | FilterMode::MipLinear
            | FilterMode::Trilinear => self.mip(uv, j),
            FilterMode::Aniso(n) => self.aniso(uv, j, n.get() as f64),
            FilterMode::Ewa => self.ewa(uv, j),
        }
    }

    fn size0(&self) -> DVec2 {
        let s = self.levels[0].size();
        DVec2::new(s.width() as f64, s.height() as f64)
    }

    fn last(&self) -> usize {
        self.levels.len() - 1
    }

    /// Texel-space Jacobian; NaN anywhere makes it zero (lod.rs totality).
    fn jacobian(&self, d: &UvDerivatives) -> Jac {
        let s = self.size0();
        let j = Jac {
            dudx: d.duv_dx.x as f64 * s.x,
            dvdx: d.duv_dx.y as f64 * s.y,
            dudy: d.duv_dy.x as f64 * s.x,
            dvdy: d.duv_dy.y as f64 * s.y,
        };
        if j.col_x().is_nan() || j.col_y().is_nan() { Jac::default() } else { j }
    }

    /// GL's clamp to `[min_lod, max_lod]`.
    fn clamp_lod(&self, lambda: f64) -> f64 {
        lambda.max(self.desc.min_lod as f64).min(self.desc.max_lod as f64)
    }

    /// The wrapped texel `(i, j)` of level `l`.
    fn texel(&self, l: usize, i: i64, j: i64) -> DVec4 {
        let img = &self.levels[l];
        let s = img.size();
        let x = wrap_index_i64(self.desc.wrap.u, i, s.width());
        let y = wrap_index_i64(self.desc.wrap.v, j, s.height());
        img.texel(x, y).as_dvec4()
    }

    fn level_size(&self, l: usize) -> DVec2 {
        let s = self.levels[l].size();
        DVec2::new(s.width() as f64, s.height() as f64)
    }

    /// Nearest: `i = wrap(floor(u * W))`.
    fn nearest(&self, l: usize, uv: DVec2) -> DVec4 {
        let s = self.level_size(l);
        let (i, _) = split(uv.x * s.x);
        let (j, _) = split(uv.y * s.y);
        self.texel(l, i, j)
    }

    /// Bilinear: `i0 = floor(u * W - 0.5)`, weight `fract(u * W - 0.5)`.
    fn bilinear(&self, l: usize, uv: DVec2) -> DVec4 {
        let s = self.level_size(l);
        let (i0, a) = split(uv.x * s.x - 0.5);
        let (j0, b) = split(uv.y * s.y - 0.5);
        self.texel(l, i0, j0) * ((1.0 - a) * (1.0 - b))
            + self.texel(l, i0 + 1, j0) * (a * (1.0 - b))
            + self.texel(l, i0, j0 + 1) * ((1.0 - a) * b)
            + self.texel(l, i0 + 1, j0 + 1) * (a * b)
    }

    fn texel_filter(&self, linear: bool, l: usize, uv: DVec2) -> DVec4 {
        if linear { self.bilinear(l, uv) } else { self.nearest(l, uv) }
    }

    /// Lerp of the texel filter in levels `floor(lambda)` and the next one
    /// (`lambda` in `[0, last]`).
    fn two_levels(&self, linear: bool, lambda: f64, uv: DVec2) -> DVec4 {
        let d = lambda.floor() as usize;
        if d >= self.last() {
            return self.texel_filter(linear, self.last(), uv);
        }
        let f = lambda - d as f64;
        self.texel_filter(linear, d, uv) * (1.0 - f) + self.texel_filter(linear, d + 1, uv) * f
    }

    /// The four GL mip filters (GL 4.6 section 8.14.3).
    fn mip(&self, uv: DVec2, j: Jac) -> DVec4 {
        let mode = self.desc.mode;
        let linear = matches!(mode, FilterMode::MipBilinear | FilterMode::Trilinear);
        let lambda = self.clamp_lod(log2_rho(j, self.desc.lod_model) + self.desc.lod_bias as f64);
        if lambda <= 0.0 {
            return self.texel_filter(linear, 0, uv);
        }
        let lambda = lambda.min(self.last() as f64);
        match mode {
            FilterMode::MipLinear | FilterMode::Trilinear => self.two_levels(linear, lambda, uv),
            _ => {
                // d = ceil(lambda + 1/2) - 1.
                let d = ((lambda + 0.5).ceil() - 1.0).max(0.0) as usize;
                self.texel_filter(linear, d.min(self.last()), uv)
            }
        }
    }

    /// Anisotropic probes (SCENES.md, Vulkan eta and lambda).
    fn aniso(&self, uv: DVec2, j: Jac, max_aniso: f64) -> DVec4 {
        let (rho_max, rho_min, major) = match self.desc.lod_model {
            LodModel::Exact => {
                let (s1, s2, v1) = j.svd();
                (s1, s2, j.apply(v1))
            }
            _ => {
                let (lx, ly) = (j.col_x().length(), j.col_y().length());
                if lx >= ly { (lx, ly, j.col_x()) } else { (ly, lx, j.col_y()) }
            }
        };
        let ratio = if rho_min > 0.0 { rho_max / rho_min } else { f64::INFINITY };
        // min/max skip a NaN operand (inf / inf), as in the fast path.
        let eta = ratio.min(max_aniso).max(1.0).min(rho_max.max(1.0));
        let n = ((eta - PROBE_COUNT_SLACK).ceil().clamp(1.0, 16.0)) as u32;
        let lambda = self.clamp_lod((rho_max / eta).log2() + self.desc.lod_bias as f64);
        let probe = |at: DVec2| {
            if lambda <= 0.0 {
                self.bilinear(0, at)
            } else {
                self.two_levels(true, lambda.min(self.last() as f64), at)
            }
        };
        if n == 1 {
            return probe(uv);
        }
        let span = major * (1.0 - 1.0 / eta) / self.size0();
        let mut sum = DVec4::ZERO;
        for i in 0..n {
            let t = i as f64 / (n - 1) as f64 - 0.5;
            sum += probe(uv + span * t);
        }
        sum / n as f64
    }

    /// EWA (pbrt-v4 style; ellipse and level choice as in `ewa.rs` docs).
    fn ewa(&self, uv: DVec2, j: Jac) -> DVec4 {
        let lambda = self.clamp_lod(log2_rho(j, self.desc.lod_model) + self.desc.lod_bias as f64);
        if lambda <= 0.0 {
            return self.bilinear(0, uv);
        }
        // The ellipse {J p : |p| <= 1}: its axes are the eigenvectors of
        // J J^T, radii the square roots of the eigenvalues.
        let (xx, xy, yy) = (
            j.dudx * j.dudx + j.dudy * j.dudy,
            j.dudx * j.dvdx + j.dudy * j.dvdy,
            j.dvdx * j.dvdx + j.dvdy * j.dvdy,
        );
        let major = (0.5 * (xx + yy) + (0.5 * (xx - yy)).hypot(xy)).max(0.0).sqrt();
        if !major.is_finite() || major <= 0.0 {
            return self.bilinear(0, uv);
        }
        let det = (j.dudx * j.dvdy - j.dudy * j.dvdx).abs();
        let minor = (det / major).min(major).max(major / EWA_MAX_ANISO);
        let theta = 0.5 * (2.0 * xy).atan2(xx - yy);
        let dir = DVec2::new(theta.cos(), theta.sin());
        let lod = self.clamp_lod(minor.log2() + self.desc.lod_bias as f64);
        let lod = lod.max(0.0).min(self.last() as f64);
        let d0 = lod.floor() as usize;
        let f = lod - d0 as f64;
        let fine = self.ewa_level(d0, uv, dir, major, minor);
        if d0 >= self.last() || f <= 0.0 {
            return fine;
        }
        fine * (1.0 - f) + self.ewa_level(d0 + 1, uv, dir, major, minor) * f
    }

    /// One level's normalised Gaussian average over the texel centres
    /// inside the ellipse (covariance scaled to the level, plus `I`).
    fn ewa_level(&self, l: usize, uv: DVec2, dir: DVec2, major: f64, minor: f64) -> DVec4 {
        let s = self.level_size(l);
        let scale = s / self.size0();
        // Sigma = S R diag(a^2, b^2) R^T S, radii capped, + I (the geometry
        // is shared with the fast path; the filtering below is not).
        let [sxx, sxy, syy] = super::Ellipse { major_dir: dir, major, minor }.level_covariance(scale);
        let det = sxx * syy - sxy * sxy;
        let c = DVec2::new(uv.x * s.x - 0.5, uv.y * s.y - 0.5);
        if !det.is_finite() || det <= 0.0 || !c.is_finite() {
            return self.bilinear(l, uv);
        }
        // Bounding box of d^T Sigma^-1 d <= 1: half-widths sqrt(Sxx), sqrt(Syy).
        let (ex, ey) = (sxx.sqrt(), syy.sqrt());
        let (x0, x1) = ((c.x - ex).ceil() as i64, (c.x + ex).floor() as i64);
        let (y0, y1) = ((c.y - ey).ceil() as i64, (c.y + ey).floor() as i64);
        let e_alpha = (-EWA_ALPHA).exp();
        let (mut sum, mut wsum) = (DVec4::ZERO, 0.0);
        for ty in y0..=y1 {
            for tx in x0..=x1 {
                let dx = tx as f64 - c.x;
                let dy = ty as f64 - c.y;
                let r2 = (syy * dx * dx - 2.0 * sxy * dx * dy + sxx * dy * dy) / det;
                if r2 < 1.0 {
                    let w = (-EWA_ALPHA * r2).exp() - e_alpha;
                    sum += self.texel(l, tx, ty) * w;
                    wsum += w;
                }
            }
        }
        if wsum > 0.0 { sum / wsum } else { self.bilinear(l, uv) }
    }
}

