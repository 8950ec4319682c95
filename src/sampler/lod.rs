//! Level of detail: from screen-space derivatives to a footprint.
//!
//! The Jacobian `J = [[dudx, dudy], [dvdx, dvdy]]` is in level-0 texels per
//! pixel (rows u, v; columns screen x, y). Norms are Euclidean. The models
//! (DESIGN.md):
//! - `Blur`: `rho = max(|J e_x|, |J e_y|)`, GL 4.6 equation 8.7 with the
//!   exact norm (GL also allows a max-abs shortcut; we never take it).
//! - `Sharp`: the minimum of the same two column lengths.
//! - `Lockheed`: `max(|row u|, |row v|)`.
//! - `Exact`: the largest singular value `sigma1` of J.
//!
//! Blur and Lockheed always lie in `[sigma1 / sqrt(2), sigma1]`.
//!
//! Totality: a NaN entry makes the whole Jacobian count as zero (the pixel
//! is treated as magnified: level 0), an infinite entry gives `lod = +inf`
//! (clamped later to the last level). Squares that underflow give
//! `lod = -inf` (magnified). No path produces a NaN LOD.

use super::mode::LodModel;
use glam::{DVec2, Vec2};

/// Screen-space derivatives of normalised texture coordinates, per pixel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UvDerivatives {
    /// d(u, v) / dx.
    pub duv_dx: Vec2,
    /// d(u, v) / dy.
    pub duv_dy: Vec2,
}

impl UvDerivatives {
    /// Derivatives from their four components.
    pub fn new(du_dx: f32, dv_dx: f32, du_dy: f32, dv_dy: f32) -> Self {
        Self { duv_dx: Vec2::new(du_dx, dv_dx), duv_dy: Vec2::new(du_dy, dv_dy) }
    }

    /// The same derivatives scaled by `s` (as if the pixel were `s` times larger).
    pub fn scaled(self, s: f32) -> Self {
        Self { duv_dx: self.duv_dx * s, duv_dy: self.duv_dy * s }
    }

    /// The Jacobian in texels per pixel of a `width x height` level 0.
    #[inline(always)]
    pub fn to_texels(self, size: Vec2) -> Jacobian {
        Jacobian {
            dudx: self.duv_dx.x * size.x,
            dvdx: self.duv_dx.y * size.y,
            dudy: self.duv_dy.x * size.x,
            dvdy: self.duv_dy.y * size.y,
        }
    }
}

/// The Jacobian of the screen-to-texel mapping, in level-0 texels per pixel.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Jacobian {
    /// du/dx in texels per pixel.
    pub dudx: f32,
    /// du/dy in texels per pixel.
    pub dudy: f32,
    /// dv/dx in texels per pixel.
    pub dvdx: f32,
    /// dv/dy in texels per pixel.
    pub dvdy: f32,
}

/// The anisotropic footprint: the longer and shorter radii and the major
/// axis (a texel-space vector of length `rho_max`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// The major radius in texels.
    pub rho_max: f32,
    /// The minor radius in texels.
    pub rho_min: f32,
    /// The major-axis vector in level-0 texels, length `rho_max`.
    pub major: Vec2,
}

impl Jacobian {
    /// Column x, `d(u, v)/dx`.
    pub fn column_x(self) -> Vec2 {
        Vec2::new(self.dudx, self.dvdx)
    }

    /// Column y, `d(u, v)/dy`.
    pub fn column_y(self) -> Vec2 {
        Vec2::new(self.dudy, self.dvdy)
    }

    /// NaN entries make the whole Jacobian zero (see module docs).
    #[inline(always)]
    fn sanitized(self) -> Self {
        let nan = self.dudx.is_nan() | self.dudy.is_nan() | self.dvdx.is_nan() | self.dvdy.is_nan();
        if nan { Self::default() } else { self }
    }

    /// `log2(rho)` for `model`, without bias or clamping; never NaN.
    #[inline(always)]
    pub fn lod(self, model: LodModel) -> f32 {
        // The sum is finite exactly when no entry is NaN or infinite (or
        // the entries are so large it overflows): one test keeps the
        // special cases off the common path.
        let total = self.dudx + self.dudy + self.dvdx + self.dvdy;
        if total.is_finite() && model != LodModel::Exact {
            return 0.5 * fast_log2(self.squared_rho(model));
        }
        self.lod_total(model)
    }

    /// The squared `rho` of the models that have one (not `Exact`).
    #[inline(always)]
    fn squared_rho(self, model: LodModel) -> f32 {
        let j = self;
        match model {
            LodModel::Blur => j.column_x().length_squared().max(j.column_y().length_squared()),
            LodModel::Sharp => j.column_x().length_squared().min(j.column_y().length_squared()),
            // Exact has no squared rho (its callers take the SVD first);
            // it shares Lockheed's arm only so the match needs no panic.
            LodModel::Lockheed | LodModel::Exact => {
                let ru = j.dudx * j.dudx + j.dudy * j.dudy;
                let rv = j.dvdx * j.dvdx + j.dvdy * j.dvdy;
                ru.max(rv)
            }
        }
    }

    /// [`Self::lod`] for every input, NaN and infinite entries included.
    #[cold]
    fn lod_total(self, model: LodModel) -> f32 {
        let j = self.sanitized();
        // An infinite entry is the coarsest LOD under every model (module
        // docs); without this, Sharp's min() would pick the finite column.
        if j.dudx.is_infinite() | j.dudy.is_infinite() | j.dvdx.is_infinite() | j.dvdy.is_infinite() {
            return f32::INFINITY;
        }
        if model == LodModel::Exact {
            return (j.singular_values().0.log2()) as f32;
        }
        // 0.5 * log2(squared norm) avoids a square root per pixel.
        let sq = j.squared_rho(model);
        0.5 * fast_log2(sq)
    }

    /// The singular values `(sigma1, sigma2)` in f64; `sigma2 = |det J| /
    /// sigma1` with `det J` in f64, so a ratio of 1e6 keeps its digits
    /// (the f32 difference of products loses about eps * ratio).
    pub fn singular_values(self) -> (f64, f64) {
        let (s1, s2, _) = self.svd();
        (s1, s2)
    }

    /// sigma1, sigma2 and the unit right singular vector v1, in f64.
    fn svd(self) -> (f64, f64, DVec2) {
        let (a, b, c, d) = (self.dudx as f64, self.dudy as f64, self.dvdx as f64, self.dvdy as f64);
        let p = a * a + c * c;
        let q = b * b + d * d;
        let r = a * b + c * d;
        let half_diff = 0.5 * (p - q);
        let s1_sq = 0.5 * (p + q) + half_diff.hypot(r);
        let sigma1 = s1_sq.sqrt();
        let det = (a * d - b * c).abs();
        let sigma2 = if sigma1 > 0.0 { (det / sigma1).min(sigma1) } else { 0.0 };
        // Eigenvector of J^T J for s1_sq from whichever row is better conditioned.
        let v_a = DVec2::new(r, s1_sq - p);
        let v_b = DVec2::new(s1_sq - q, r);
        let v = if v_a.length_squared() >= v_b.length_squared() { v_a } else { v_b };
        let v1 = if v.length_squared() > 0.0 && v.is_finite() {
            v.normalize()
        } else if p >= q {
            DVec2::X
        } else {
            DVec2::Y
        };
        (sigma1, sigma2, v1)
    }

    /// The anisotropic footprint for `model`: columns of J for blur, sharp
    /// and lockheed; singular values and `J v1` for exact (SCENES.md).
    pub fn footprint(self, model: LodModel) -> Footprint {
        let j = self.sanitized();
        match model {
            LodModel::Exact => {
                let (s1, s2, v1) = j.svd();
                let major = DVec2::new(
                    j.dudx as f64 * v1.x + j.dudy as f64 * v1.y,
                    j.dvdx as f64 * v1.x + j.dvdy as f64 * v1.y,
                );
                Footprint { rho_max: s1 as f32, rho_min: s2 as f32, major: major.as_vec2() }
            }
            _ => {
                let (cx, cy) = (j.column_x(), j.column_y());
                let (lx, ly) = (cx.length(), cy.length());
                if lx >= ly {
                    Footprint { rho_max: lx, rho_min: ly, major: cx }
                } else {
                    Footprint { rho_max: ly, rho_min: lx, major: cy }
                }
            }
        }
    }
}

pub(crate) const LOG2_TABLE_BITS: u32 = 8;
const LOG2_TABLE_SIZE: usize = 1 << LOG2_TABLE_BITS;

/// `[log2(1 + k / 256), log2(1 + (k + 1) / 256) - log2(1 + k / 256)]` for
/// `k = 0..256` (f32 values, the difference taken in f32), built at compile
/// time so no lookup pays for a lazy-initialisation check.
pub(crate) static LOG2_TABLE: [[f32; 2]; LOG2_TABLE_SIZE] = log2_table();

/// `ln(y)` for `y` in `[1, 2]` by `2 atanh((y - 1) / (y + 1))`: with
/// `z <= 1/3` forty terms of the series are far below f64 precision.
const fn ln_1_to_2(y: f64) -> f64 {
    let z = (y - 1.0) / (y + 1.0);
    let (z2, mut term, mut sum) = (z * z, z, 0.0);
    let mut n = 0;
    while n < 40 {
        sum += term / (2 * n + 1) as f64;
        term *= z2;
        n += 1;
    }
    2.0 * sum
}

/// `log2(1 + k / 256)` rounded to f32.
const fn log2_entry(k: usize) -> f32 {
    (ln_1_to_2(1.0 + k as f64 / LOG2_TABLE_SIZE as f64) / std::f64::consts::LN_2) as f32
}

const fn log2_table() -> [[f32; 2]; LOG2_TABLE_SIZE] {
    let mut t = [[0.0; 2]; LOG2_TABLE_SIZE];
    let mut k = 0;
    while k < LOG2_TABLE_SIZE {
        let (a, b) = (log2_entry(k), log2_entry(k + 1));
        t[k] = [a, b - a];
        k += 1;
    }
    t
}

/// `log2(x)` from the exponent bits and a 257-entry table of the mantissa's
/// log, linearly interpolated: absolute error below 3e-6 plus the f32
/// rounding of the result (the LOD's
/// fraction is a lerp weight, where 3e-6 is invisible), exact at powers of
/// two (so `rho = 1` is exactly LOD 0, the magnification threshold), and
/// monotone. Zero, subnormal, infinite and NaN inputs take `f32::log2`.
#[inline(always)]
pub fn fast_log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let exp = (bits >> 23) as i32; // sign bit set => >= 256
    if !(1..255).contains(&exp) {
        return x.log2();
    }
    let mant = bits & 0x007f_ffff;
    let shift = 23 - LOG2_TABLE_BITS;
    let k = (mant >> shift) as usize;
    let frac = (mant & ((1 << shift) - 1)) as f32 * (1.0 / (1u32 << shift) as f32);
    let [base, step] = LOG2_TABLE[k];
    (exp - 127) as f32 + base + step * frac
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_log2_is_within_3e6_exact_at_powers_of_two_and_monotone() {
        let mut prev = f32::NEG_INFINITY;
        for i in 0..200_000 {
            let x = 1e-6f32 * 1.0002f32.powi(i);
            let got = fast_log2(x);
            // Interpolation error plus the f32 rounding of the result.
            let exact = (x as f64).log2();
            assert!((got as f64 - exact).abs() < 3e-6 + exact.abs() * 1.2e-7, "{x}");
            assert!(got >= prev, "not monotone at {x}");
            prev = got;
        }
        for k in -126..128 {
            assert_eq!(fast_log2(2f32.powi(k)), k as f32);
        }
        assert_eq!(fast_log2(0.0), f32::NEG_INFINITY);
        assert_eq!(fast_log2(f32::INFINITY), f32::INFINITY);
        assert!(fast_log2(f32::NAN).is_nan() && fast_log2(-1.0).is_nan());
    }

    fn jac(dudx: f32, dudy: f32, dvdx: f32, dvdy: f32) -> Jacobian {
        Jacobian { dudx, dudy, dvdx, dvdy }
    }

    #[test]
    fn design_check_matrix_gives_blur_one_lockheed_and_sigma_sqrt2() {
        let j = jac(1.0, 1.0, 0.0, 0.0);
        assert!((j.lod(LodModel::Blur) - 0.0).abs() < 1e-6);
        assert!((j.lod(LodModel::Lockheed) - 0.5).abs() < 1e-6);
        let (s1, s2) = j.singular_values();
        assert!((s1 - 2f64.sqrt()).abs() < 1e-12 && s2 == 0.0);
        assert!((j.lod(LodModel::Exact) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn exact_major_axis_has_length_sigma1_along_the_stretch() {
        // x maps to 8 texels along u; y to 1 texel along v.
        let f = jac(8.0, 0.0, 0.0, 1.0).footprint(LodModel::Exact);
        assert!((f.rho_max - 8.0).abs() < 1e-5 && (f.rho_min - 1.0).abs() < 1e-5);
        assert!((f.major.x.abs() - 8.0).abs() < 1e-5 && f.major.y.abs() < 1e-5);
    }

    #[test]
    fn extreme_anisotropy_keeps_sigma2_digits() {
        // det = 1e6 * 1e-6 * ... rotated 30 degrees: sigma1 = 1e6, sigma2 = 1.
        let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
        let j = jac((1e6 * c) as f32, -s as f32, (1e6 * s) as f32, c as f32);
        let (s1, s2) = j.singular_values();
        assert!((s1 / 1e6 - 1.0).abs() < 1e-6, "{s1}");
        assert!((s2 - 1.0).abs() < 1e-3, "{s2}");
    }

    #[test]
    fn nan_is_magnified_and_infinity_is_coarsest() {
        let nan = jac(f32::NAN, 1.0, 0.0, 1.0);
        for m in LodModel::all() {
            assert_eq!(nan.lod(m), f32::NEG_INFINITY);
            assert_eq!(jac(f32::INFINITY, 0.0, 0.0, 1.0).lod(m), f32::INFINITY);
        }
        let f = nan.footprint(LodModel::Exact);
        assert!(f.rho_max == 0.0 && f.major.is_finite());
    }
}
