//! The ground truth: converged per-pixel supersampling of the exact
//! perspective mapping, independent of the rasterizer (docs/scene-format.md, "Ground
//! truth and metrics").
//!
//! # Definition
//!
//! The ideal pixel `(i, j)` is the mean over its square `[i, i+1] x [j, j+1]`
//! of the scene as a point function: at each screen point, the nearest
//! visible triangle (depth test LESS in drawing order, window depth compared
//! as f32, cleared to 1.0) shows the level-0 texture reconstructed
//! BILINEARLY with the scene's wrap; where nothing is visible, the clear
//! colour. That is a box filter of one pixel over the bilinear
//! reconstruction, so at one texel per pixel the truth is the texture
//! filtered by `[1, 6, 1] / 8` on each axis.
//!
//! Bump-mapped materials ([`render_truth_material`], [`TruthMaterial`])
//! show, instead of the base texture, the colour the bump formulas give
//! with every texture (base, heights, du/dv, luminance, environment)
//! reconstructed bilinearly from level 0 under the scene's wrap; the
//! environment coordinates `(s, t)` are interpolated exactly like uv
//! (rebased per triangle, perspective-correct); [`TruthMaterial`] gives
//! the formulas.
//!
//! # Point evaluation (no clipping needed)
//!
//! Each triangle is set up in 2D homogeneous screen coordinates
//! `(X, Y, W) = ((x + w) / 2 * width, (w - y) / 2 * height, w)` (Olano and
//! Greer, "Triangle scan conversion using 2D homogeneous coordinates",
//! 1997). With `M` the 3x3 matrix of the three vertices as columns, the
//! screen point `p = (px, py, 1)` has un-normalised weights
//! `E = adj(M) p`; `lambda = E / sum(E)` are the perspective-correct
//! barycentrics, i.e. the clip-space point seen at `p` is
//! `P = sum(lambda_k V_k)`. A point counts when every `lambda_k >= 0` and
//! `P` lies in the GL view volume (`w > 0`, `-w <= z <= w`); that handles
//! triangles crossing the near or far plane, even through `w <= 0`, without
//! clipping. Attributes (`u`, `v`, `z`, `w`) are the same weighted sums, so
//! interpolation is perspective-correct by construction. All in f64; uv are
//! first rebased per triangle by whole periods (1 on repeat axes, 2 on
//! mirror axes, never on clamp axes) so a 1e7 offset renders like 0.
//!
//! # Integration and the convergence criterion
//!
//! Per pixel, stratified jittered supersampling on `n x n` grids, `n` a
//! power of two growing by 2 per level, with deterministic per-sample
//! jitter (a hash of seed, pixel, level and sample; independent across
//! levels so two levels are two independent estimates):
//!
//! 1. A probe level at `n = min_grid` (4) estimates the footprint `sigma`,
//!    the largest number of texels per pixel along a screen axis (GL's rho,
//!    Euclidean, from the analytic Jacobian of the covering triangle at each
//!    covered probe sample). The first level that may stop is
//!    `n_min = next_pow2(samples_per_texel * sigma)` clamped to
//!    `[2 * min_grid, max_grid]`, so a minified pixel is never judged
//!    converged from samples that skip whole texels.
//! 2. Levels `n_min / 2, n_min, 2 n_min, ...` are evaluated (the probe
//!    serves as the first when `n_min = 2 * min_grid`).
//! 3. A pixel stops at level `n >= n_min` when BOTH, in 8-bit units and on
//!    every RGB channel: `255 |m_n - m_{n/2}| <= tolerance` (the last two
//!    levels agree) and `255 SE_n <= tolerance`, where `SE_n` is the
//!    collapsed-strata standard-error estimate of level `n` (horizontally
//!    adjacent strata paired: `SE^2 = sum (f_a - f_b)^2 / N^2`, `N = n^2`;
//!    conservative, see Cochran, "Sampling Techniques", 5A.12). The second
//!    condition keeps two unlucky levels that agree by chance from stopping
//!    a pixel whose samples still vary a lot.
//! 4. Or it stops at `n = max_grid` (counted as capped in [`TruthStats`]).
//!
//! Box strata (option `box_strata`, experimental and OFF by default, textures up to
//! [`MAX_SAT_ENTRIES`](super::sat) entries): a covered stratum whose
//! texel-space footprint (the Jacobian's parallelogram) has a bounding box at
//! least 2 texels long is valued by the exact mean of the bilinear
//! reconstruction over that box (summed-area table) instead of one point;
//! pairs of two such strata are left out of `SE_n`. The box blurs by at most
//! one stratum, so every level is a consistent estimate that converges to
//! the definition as `n` grows (boxes shrink below 2 texels and the
//! stratum becomes a point sample again).
//!
//! The pixel's value is the last level's mean. [`Truth::residual`] is the
//! RMSE, in 8-bit units over all RGB values, of the difference between each
//! pixel's last two levels (0 for pixels that no triangle touches, which are
//! exactly the clear colour). The last level is the better of the two, so
//! the residual is a conservative estimate of the truth's own RMSE.

use super::bump::TruthMaterial;
use super::sat::Sat;
use crate::error::{Error, Result};
use crate::sampler::{Wrap, WrapMode, wrap_index_i64};
use crate::scene::{Scene, Triangle};
use crate::texture::LinearImage;
use std::path::Path;
use std::time::{Duration, Instant};

/// The largest grid side accepted in [`TruthOptions::max_grid`]: 4096^2
/// samples per level keeps per-pixel counts in u32.
pub const MAX_TRUTH_GRID: u32 = 4096;

/// Side of the square screen tiles used to bin triangles.
const TILE: u32 = 16;

/// How hard [`render_truth`] works; see the module docs for the criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthOptions {
    /// Per-pixel stop tolerance in 8-bit units (on both the level difference
    /// and the standard-error estimate). Default 0.5.
    pub tolerance: f64,
    /// Grid side of the probe level (a power of two, >= 2). Default 4.
    pub min_grid: u32,
    /// Grid side at which a pixel stops regardless (a power of two,
    /// `>= 2 * min_grid`, `<= MAX_TRUTH_GRID`). Default 256.
    pub max_grid: u32,
    /// Samples per texel along the footprint's major screen axis before a
    /// pixel may stop (> 0). Default 1.
    pub samples_per_texel: f64,
    /// Seed of the jitter sequence. Default 0.
    pub seed: u64,
    /// Integrate strata whose texel-space footprint is large exactly over
    /// its bounding box (summed-area table) instead of point-sampling them.
    /// Default false (plain point supersampling). EXPERIMENTAL: with boxes
    /// that overlap their neighbours two levels can agree by chance while
    /// both are biased (a 4-texel checker at 16 texels per pixel stopped
    /// 6 units off), so it is not the default.
    pub box_strata: bool,
}

impl Default for TruthOptions {
    fn default() -> Self {
        Self {
            tolerance: 0.5,
            min_grid: 4,
            max_grid: 256,
            samples_per_texel: 1.0,
            seed: 0,
            box_strata: false,
        }
    }
}

impl TruthOptions {
    /// Checks the options; errors name the bad value.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::InvalidTarget(format!("truth options: {m}")));
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return bad(format!(
                "tolerance {} must be finite and > 0",
                self.tolerance
            ));
        }
        if !(self.samples_per_texel.is_finite() && self.samples_per_texel > 0.0) {
            return bad(format!(
                "samples_per_texel {} must be finite and > 0",
                self.samples_per_texel
            ));
        }
        if !self.min_grid.is_power_of_two() || self.min_grid < 2 {
            return bad(format!(
                "min_grid {} must be a power of two >= 2",
                self.min_grid
            ));
        }
        if !self.max_grid.is_power_of_two()
            || self.max_grid < 2 * self.min_grid
            || self.max_grid > MAX_TRUTH_GRID
        {
            return bad(format!(
                "max_grid {} must be a power of two in {}..={MAX_TRUTH_GRID}",
                self.max_grid,
                2 * self.min_grid
            ));
        }
        Ok(())
    }
}

/// Summary of a truth run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TruthStats {
    /// Samples taken over the whole image (all levels).
    pub total_samples: u64,
    /// The most samples any one pixel took.
    pub max_samples_per_pixel: u32,
    /// Pixels that reached `max_grid` without meeting the tolerance.
    pub capped_pixels: u64,
    /// Pixels that no triangle's bounding box touched (exactly the clear colour).
    pub empty_pixels: u64,
    /// Wall time of [`render_truth`].
    pub elapsed: Duration,
}

/// A ground-truth image: linear RGBA in f64 per pixel, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Truth {
    width: u32,
    height: u32,
    pixels: Vec<[f64; 4]>,
    samples: Vec<u32>,
    pixel_residual: Vec<f32>,
    residual: f64,
    stats: TruthStats,
}

impl Truth {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }
    /// Linear RGBA of every pixel, row-major, row 0 at the top.
    pub fn pixels(&self) -> &[[f64; 4]] {
        &self.pixels
    }
    /// Linear RGBA of pixel `(x, y)` (indices clamped into the image).
    pub fn pixel(&self, x: u32, y: u32) -> [f64; 4] {
        let x = x.min(self.width - 1) as usize;
        let y = y.min(self.height - 1) as usize;
        self.pixels[y * self.width as usize + x]
    }
    /// Samples each pixel took (all levels; 0 for untouched pixels).
    pub fn samples(&self) -> &[u32] {
        &self.samples
    }
    /// Per pixel, the largest RGB difference between its last two levels,
    /// in 8-bit units (a map of where the truth is least certain).
    pub fn pixel_residual(&self) -> &[f32] {
        &self.pixel_residual
    }
    /// RMSE in 8-bit units over all RGB values between each pixel's last
    /// two refinement levels: `sqrt(mean((255 (a - b))^2))`.
    pub fn residual(&self) -> f64 {
        self.residual
    }
    /// Counts and time of the run.
    pub fn stats(&self) -> &TruthStats {
        &self.stats
    }

    /// The image quantised as the output rule does:
    /// `q = floor(clamp(x, 0, 1) * 255 + 0.5)` per channel (NaN maps to 0),
    /// RGBA8 row-major.
    pub fn to_rgba8(&self) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| p.map(quantize_f64))
            .collect()
    }

    /// The quantised image as an `image` buffer.
    pub fn to_image(&self) -> Result<image::RgbaImage> {
        image::RgbaImage::from_raw(self.width, self.height, self.to_rgba8())
            .ok_or_else(|| Error::InvalidTarget("truth buffer does not match its size".into()))
    }

    /// Writes the quantised image as an RGBA8 PNG (linear values, as the
    /// renderer's output is).
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        self.to_image()?.save(path).map_err(|source| Error::Image {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// The output quantisation rule of docs/scene-format.md in f64.
pub(crate) fn quantize_f64(x: f64) -> u8 {
    let c = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    (c * 255.0 + 0.5).floor() as u8
}

/// One triangle ready for point queries: `E_k(p) = e[k] . (px, py, 1)`,
/// and the attribute numerators `n_a = sum_k a_k e[k]`, so that at `p`
/// `a = (n_a . p) / (s . p)` with `s = sum_k e[k]`.
#[derive(Debug, Clone, Copy)]
struct Prepared {
    e: [[f64; 3]; 3],
    s: [f64; 3],
    nu: [f64; 3],
    nv: [f64; 3],
    /// Numerators of the environment coordinates (zero without them).
    ns: [f64; 3],
    nt: [f64; 3],
    nz: [f64; 3],
    nw: [f64; 3],
    /// Conservative screen bounds `[x0, y0, x1, y1]` of the visible part.
    bbox: [f64; 4],
}

#[inline(always)]
fn dot3(a: &[f64; 3], x: f64, y: f64) -> f64 {
    a[0] * x + a[1] * y + a[2]
}

/// The whole-period shift that brings `min(coords)` into `[0, period)`.
fn rebase_shift(mode: WrapMode, coords: [f64; 3]) -> f64 {
    match mode.period() {
        Some(p) => (coords[0].min(coords[1]).min(coords[2]) / p).floor() * p,
        None => 0.0,
    }
}

/// Sets up one triangle with its environment coordinates `env` (rebased
/// like uv); `None` if nothing of it can be visible.
fn prepare(
    tri: &Triangle,
    env: Option<&[[f64; 2]; 3]>,
    wrap: Wrap,
    width: f64,
    height: f64,
) -> Option<Prepared> {
    let c = tri.map(|v| v.clip);
    // Entirely outside the near plane (z < -w) or far plane (z > w), or
    // behind the eye: nothing visible.
    if c.iter().all(|p| p[2] < -p[3])
        || c.iter().all(|p| p[2] > p[3])
        || c.iter().all(|p| p[3] <= 0.0)
    {
        return None;
    }
    // Columns of M: 2D homogeneous screen coordinates of each vertex.
    let m: [[f64; 3]; 3] = c.map(|p| {
        [
            (p[0] + p[3]) * 0.5 * width,
            (p[3] - p[1]) * 0.5 * height,
            p[3],
        ]
    });
    // Rows of adj(M): E_k = (m_{k+1} x m_{k+2}) . p (Olano and Greer 1997).
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let e = [cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1])];
    // det(M) = m_0 . (m_1 x m_2); zero means the triangle projects to a
    // line (zero area, or its plane passes through the eye): GL draws nothing.
    let det = m[0][0] * e[0][0] + m[0][1] * e[0][1] + m[0][2] * e[0][2];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let su = rebase_shift(wrap.u, tri.map(|v| v.uv[0]));
    let sv = rebase_shift(wrap.v, tri.map(|v| v.uv[1]));
    let weighted = |a: [f64; 3]| -> [f64; 3] {
        std::array::from_fn(|r| a[0] * e[0][r] + a[1] * e[1][r] + a[2] * e[2][r])
    };
    let (ns, nt) = match env {
        Some(st) => {
            let ss = rebase_shift(wrap.u, st.map(|c| c[0]));
            let st_shift = rebase_shift(wrap.v, st.map(|c| c[1]));
            (
                weighted(st.map(|c| c[0] - ss)),
                weighted(st.map(|c| c[1] - st_shift)),
            )
        }
        None => ([0.0; 3], [0.0; 3]),
    };
    Some(Prepared {
        e,
        s: weighted([1.0; 3]),
        nu: weighted(tri.map(|v| v.uv[0] - su)),
        nv: weighted(tri.map(|v| v.uv[1] - sv)),
        ns,
        nt,
        nz: weighted(c.map(|p| p[2])),
        nw: weighted(c.map(|p| p[3])),
        bbox: visible_bbox(&c, width, height),
    })
}

/// Screen bounds of the triangle clipped to the near and far planes
/// (Sutherland-Hodgman in clip space against `z + w >= 0` and `w - z >= 0`,
/// which together imply `w >= 0`), clamped to the target. When a clipped
/// vertex is at `w ~ 0` the bounds are the whole target (only culling uses
/// them, the point test decides coverage).
fn visible_bbox(c: &[[f64; 4]; 3], width: f64, height: f64) -> [f64; 4] {
    let full = [0.0, 0.0, width, height];
    let mut poly: Vec<[f64; 4]> = c.to_vec();
    for plane in [|p: &[f64; 4]| p[2] + p[3], |p: &[f64; 4]| p[3] - p[2]] {
        let mut out = Vec::with_capacity(poly.len() + 1);
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            let (da, db) = (plane(&a), plane(&b));
            if da >= 0.0 {
                out.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                out.push(std::array::from_fn(|r| a[r] + t * (b[r] - a[r])));
            }
        }
        poly = out;
    }
    if poly.is_empty() {
        return [0.0; 4];
    }
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in &poly {
        if p[3] <= 1e-300 {
            return full;
        }
        let px = (p[0] / p[3] + 1.0) * 0.5 * width;
        let py = (1.0 - p[1] / p[3]) * 0.5 * height;
        if !(px.is_finite() && py.is_finite()) {
            return full;
        }
        x0 = x0.min(px);
        x1 = x1.max(px);
        y0 = y0.min(py);
        y1 = y1.max(py);
    }
    [x0.max(0.0), y0.max(0.0), x1.min(width), y1.min(height)]
}

/// Bilinear reconstruction of level 0 at `(u, v)`: texel centres at +0.5,
/// `i0 = floor(u W - 0.5)`, `i1 = i0 + 1`, each wrapped on the integer index
/// as GL 4.6 section 8.14.2 does.
#[inline]
pub(super) fn bilinear(img: &LinearImage, wrap: Wrap, u: f64, v: f64) -> [f64; 4] {
    let (w, h) = (img.size().width(), img.size().height());
    let x = u * w as f64 - 0.5;
    let y = v * h as f64 - 0.5;
    let (xf, yf) = (x.floor(), y.floor());
    let (fx, fy) = (x - xf, y - yf);
    // `as` saturates, and wrap_index_i64 is total on every i64.
    let (i0, j0) = (xf as i64, yf as i64);
    let xa = wrap_index_i64(wrap.u, i0, w) as usize;
    let xb = wrap_index_i64(wrap.u, i0.saturating_add(1), w) as usize;
    let ya = wrap_index_i64(wrap.v, j0, h) as usize;
    let yb = wrap_index_i64(wrap.v, j0.saturating_add(1), h) as usize;
    let t = img.texels();
    let wu = w as usize;
    let fetch = |x: usize, y: usize| t[y * wu + x].to_array().map(f64::from);
    let (a, b, c, d) = (fetch(xa, ya), fetch(xb, ya), fetch(xa, yb), fetch(xb, yb));
    std::array::from_fn(|k| {
        let top = a[k] + fx * (b[k] - a[k]);
        let bot = c[k] + fx * (d[k] - c[k]);
        top + fy * (bot - top)
    })
}

/// What is seen at one screen point.
enum Hit {
    Background,
    /// Candidate index, the point's uv and `s = sum(E)` there.
    Texture(usize, f64, f64, f64),
}

/// The nearest visible triangle at `(x, y)`: depth test LESS in drawing
/// order against a depth cleared to 1.0, window depth `(ndc_z + 1) / 2`
/// compared as f32.
#[inline]
fn resolve(cands: &[&Prepared], x: f64, y: f64) -> Hit {
    let mut best_depth = 1.0f32;
    let mut best: Option<(usize, f64)> = None;
    for (k, t) in cands.iter().enumerate() {
        let s = dot3(&t.s, x, y);
        let e0 = dot3(&t.e[0], x, y);
        let e1 = dot3(&t.e[1], x, y);
        let e2 = dot3(&t.e[2], x, y);
        // lambda_k = E_k / s >= 0 for all k (s = 0: point at infinity).
        let inside = if s > 0.0 {
            e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0
        } else if s < 0.0 {
            e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0
        } else {
            false
        };
        if !inside {
            continue;
        }
        // w = nw / s > 0 and -w <= z <= w, multiplied through by s^2 > 0.
        let nw = dot3(&t.nw, x, y);
        let nz = dot3(&t.nz, x, y);
        if nw * s <= 0.0 || nz.abs() > nw.abs() {
            continue;
        }
        let depth = ((nz / nw + 1.0) * 0.5) as f32;
        if depth < best_depth {
            best_depth = depth;
            best = Some((k, s));
        }
    }
    match best {
        None => Hit::Background,
        Some((k, s)) => {
            let t = cands[k];
            Hit::Texture(k, dot3(&t.nu, x, y) / s, dot3(&t.nv, x, y) / s, s)
        }
    }
}

/// The analytic Jacobian in texels per pixel `[dudx, dvdx, dudy, dvdy]`
/// of candidate `t` at `(x, y)` with uv `(u, v)`:
/// `du/dx = (nu_x - u s_x) / s`, likewise for the others.
fn jacobian(t: &Prepared, x: f64, y: f64, u: f64, v: f64, tw: f64, th: f64) -> [f64; 4] {
    let s = dot3(&t.s, x, y);
    [
        (t.nu[0] - u * t.s[0]) / s * tw,
        (t.nv[0] - v * t.s[0]) / s * th,
        (t.nu[1] - u * t.s[1]) / s * tw,
        (t.nv[1] - v * t.s[1]) / s * th,
    ]
}

/// The Jacobian of the environment coordinates `(s, t)` (value `st` at
/// `(x, y)`) in texels per pixel of a `(ew, eh)` map, as [`jacobian`].
fn jacobian_st(p: &Prepared, x: f64, y: f64, st: [f64; 2], ew: f64, eh: f64) -> [f64; 4] {
    let s = dot3(&p.s, x, y);
    [
        (p.ns[0] - st[0] * p.s[0]) / s * ew,
        (p.nt[0] - st[1] * p.s[0]) / s * eh,
        (p.ns[1] - st[0] * p.s[1]) / s * ew,
        (p.nt[1] - st[1] * p.s[1]) / s * eh,
    ]
}

/// Texels per pixel along the longer screen axis (GL's rho, Euclidean).
fn rho(j: [f64; 4]) -> f64 {
    let r = j[0].hypot(j[1]).max(j[2].hypot(j[3]));
    if r.is_finite() { r } else { f64::MAX }
}

/// A stratum whose footprint's bounding box is at least this many texels
/// on its longer side is box-integrated; smaller ones are point-sampled
/// (a box of a texel or two holds little variance, and the point sample
/// is exact where the box is only an approximation of the footprint).
const BOX_MIN_TEXELS: f64 = 2.0;
/// The shorter side of an integrated box is widened to this many texels so
/// the summed-area differences keep their precision. The widening vanishes
/// with refinement: once the longer side is below [`BOX_MIN_TEXELS`] the
/// stratum is point-sampled.
const BOX_MIN_SIDE: f64 = 0.5;
/// Largest box half-side in texels (keeps prefix indices far inside i64).
const BOX_MAX_HALF: f64 = 1e12;

/// SplitMix64 finaliser (Steele, Lea and Flood 2014): a fast, well-mixed
/// 64-bit hash for the deterministic jitter.
#[inline(always)]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Two uniforms in [0, 1) from one hash (32 bits each).
#[inline(always)]
fn jitter(h: u64) -> (f64, f64) {
    const S: f64 = 1.0 / 4_294_967_296.0;
    ((h >> 32) as f64 * S, (h & 0xFFFF_FFFF) as f64 * S)
}

/// One refinement level's estimate of a pixel.
struct Level {
    mean: [f64; 4],
    /// Collapsed-strata standard error per RGB channel (module docs).
    se: [f64; 3],
    /// Largest footprint seen at a covered sample (texels per pixel).
    sigma: f64,
}

struct PixelCtx<'a> {
    material: &'a TruthMaterial<'a>,
    wrap: Wrap,
    clear: [f64; 4],
    seed: u64,
    /// Largest width and height of the images read at uv (the base's
    /// alone for a plain material).
    tw: f64,
    th: f64,
    /// The environment map's size (EMBM).
    env_size: Option<(f64, f64)>,
    sat: Option<Sat>,
}

impl PixelCtx<'_> {
    /// The value of one stratum of side `h` pixels around a covered sample
    /// at `(u, v)`: the bilinear point value, or, when the stratum's
    /// footprint (the parallelogram `J [-h/2, h/2]^2`, approximated by its
    /// bounding box) spans at least [`BOX_MIN_TEXELS`], the exact mean of
    /// the bilinear reconstruction over that box. Either way the level is a
    /// consistent estimate: as `h -> 0` every stratum is point-sampled.
    #[inline]
    fn stratum_value(&self, jac: [f64; 4], h: f64, u: f64, v: f64) -> ([f64; 4], bool) {
        if let Some(sat) = &self.sat {
            let ex = 0.5 * h * (jac[0].abs() + jac[2].abs());
            let ey = 0.5 * h * (jac[1].abs() + jac[3].abs());
            if ex.max(ey) * 2.0 >= BOX_MIN_TEXELS && ex.is_finite() && ey.is_finite() {
                let ex = ex.clamp(0.5 * BOX_MIN_SIDE, BOX_MAX_HALF);
                let ey = ey.clamp(0.5 * BOX_MIN_SIDE, BOX_MAX_HALF);
                let (s, t) = (u * self.tw - 0.5, v * self.th - 0.5);
                if s.abs() < BOX_MAX_HALF && t.abs() < BOX_MAX_HALF {
                    return (sat.box_mean(s - ex, s + ex, t - ey, t + ey), true);
                }
            }
        }
        (bilinear(&self.material.base, self.wrap, u, v), false)
    }

    /// The colour of a covered point of candidate `p` at `(x, y)` with uv
    /// `(u, v)` and `s = sum(E)` there, and whether it was box-integrated;
    /// `sigma` grows to the footprint when `want_sigma`.
    #[inline]
    fn shade(
        &self,
        p: &Prepared,
        (x, y, s): (f64, f64, f64),
        (u, v): (f64, f64),
        h: f64,
        want_sigma: bool,
        sigma: &mut f64,
    ) -> ([f64; 4], bool) {
        let jac = jacobian(p, x, y, u, v, self.tw, self.th);
        if want_sigma {
            *sigma = sigma.max(rho(jac));
        }
        if self.material.is_plain() {
            return self.stratum_value(jac, h, u, v);
        }
        let mut st = [0.0; 2];
        if let Some((ew, eh)) = self.env_size {
            st = [dot3(&p.ns, x, y) / s, dot3(&p.nt, x, y) / s];
            if want_sigma {
                *sigma = sigma.max(rho(jacobian_st(p, x, y, st, ew, eh)));
            }
        }
        let base = bilinear(&self.material.base, self.wrap, u, v);
        (self.material.bump_colour(self.wrap, base, u, v, st), false)
    }

    /// Stratified jittered estimate of pixel `(i, j)` on an `n x n` grid.
    fn level(&self, cands: &[&Prepared], i: u32, j: u32, n: u32, want_sigma: bool) -> Level {
        let key = mix64(self.seed ^ mix64(((j as u64) << 32) | i as u64) ^ ((n as u64) << 52));
        let inv = 1.0 / n as f64;
        let mut sum = [0.0f64; 4];
        let mut pair_sq = [0.0f64; 3];
        let mut sigma = 0.0f64;
        let mut prev = [0.0f64; 4];
        let mut prev_boxed = false;
        for sy in 0..n {
            for sx in 0..n {
                let h = mix64(key ^ ((sy as u64) << 16 | sx as u64));
                let (jx, jy) = jitter(h);
                let x = i as f64 + (sx as f64 + jx) * inv;
                let y = j as f64 + (sy as f64 + jy) * inv;
                let (c, boxed) = match resolve(cands, x, y) {
                    Hit::Background => (self.clear, false),
                    Hit::Texture(k, u, v, s) => {
                        self.shade(cands[k], (x, y, s), (u, v), inv, want_sigma, &mut sigma)
                    }
                };
                for ch in 0..4 {
                    sum[ch] += c[ch];
                }
                // Pairs of box-integrated strata are left out: their values
                // differ by real content, but their sum is nearly a
                // partition of the footprint, so that spread is not the
                // estimator's error (the level difference still judges it).
                if sx & 1 == 1 && !(boxed && prev_boxed) {
                    for ch in 0..3 {
                        let d = c[ch] - prev[ch];
                        pair_sq[ch] += d * d;
                    }
                }
                prev = c;
                prev_boxed = boxed;
            }
        }
        let count = (n as f64) * (n as f64);
        Level {
            mean: sum.map(|s| s / count),
            se: pair_sq.map(|s| s.sqrt() / count),
            sigma,
        }
    }
}

/// Result of one pixel.
#[derive(Clone, Copy, Default)]
struct PixelOut {
    value: [f64; 4],
    /// Sum over RGB of (255 (last - previous))^2.
    residual_sq: f64,
    max_diff: f32,
    samples: u32,
    capped: bool,
    empty: bool,
}

fn render_pixel(
    ctx: &PixelCtx,
    opts: &TruthOptions,
    cands: &[&Prepared],
    i: u32,
    j: u32,
) -> PixelOut {
    if cands.is_empty() {
        return PixelOut {
            value: ctx.clear,
            empty: true,
            ..Default::default()
        };
    }
    let tol = opts.tolerance / 255.0;
    let probe = ctx.level(cands, i, j, opts.min_grid, true);
    let mut samples = opts.min_grid * opts.min_grid;
    // With box strata a stratum integrates its whole footprint, so no
    // footprint-based minimum level is needed.
    let want = if ctx.sat.is_some() {
        1
    } else {
        (probe.sigma * opts.samples_per_texel)
            .min(opts.max_grid as f64)
            .ceil()
            .max(1.0) as u32
    };
    let n_min = want
        .next_power_of_two()
        .clamp(2 * opts.min_grid, opts.max_grid);
    let (mut prev, mut n) = if n_min / 2 > opts.min_grid {
        samples += (n_min / 2) * (n_min / 2);
        (ctx.level(cands, i, j, n_min / 2, false), n_min)
    } else {
        (probe, 2 * opts.min_grid)
    };
    loop {
        let cur = ctx.level(cands, i, j, n, false);
        samples += n * n;
        let diff = (0..3)
            .map(|c| (cur.mean[c] - prev.mean[c]).abs())
            .fold(0.0, f64::max);
        let se = cur.se.iter().copied().fold(0.0, f64::max);
        let converged = diff <= tol && se <= tol;
        if converged || n >= opts.max_grid {
            let residual_sq = (0..3)
                .map(|c| (255.0 * (cur.mean[c] - prev.mean[c])).powi(2))
                .sum();
            return PixelOut {
                value: cur.mean,
                residual_sq,
                max_diff: (255.0 * diff) as f32,
                samples,
                capped: !converged,
                empty: false,
            };
        }
        prev = cur;
        n *= 2;
    }
}

/// Renders the ground truth of `scene` textured by `image` (level 0, linear
/// RGBA; e.g. [`crate::Texture::reference_image`]). See the module docs for
/// the definition and the convergence criterion. The result is the same
/// with or without the `parallel` feature and for any thread count.
pub fn render_truth(scene: &Scene, image: &LinearImage, opts: &TruthOptions) -> Result<Truth> {
    render_truth_material(scene, &TruthMaterial::plain(image), opts)
}

/// Renders the ground truth of `scene` drawn with `material` (plain,
/// emboss or EMBM; see [`TruthMaterial`] and docs/scene-format.md, "Bump
/// mapping"): the same box average over each pixel and the same
/// convergence criterion, applied to the final colour. For a plain
/// material this is [`render_truth`], bit for bit. With bump maps, the
/// probe's footprint is the largest over the images read at uv (and, for
/// EMBM, the environment map through the Jacobian of `(s, t)`), and
/// `box_strata` is ignored (the bump formulas are not linear in the
/// texels). EMBM needs the scene's environment coordinates
/// ([`Scene::with_env_coords`]); without them this is an error.
pub fn render_truth_material(
    scene: &Scene,
    material: &TruthMaterial,
    opts: &TruthOptions,
) -> Result<Truth> {
    opts.validate()?;
    material.validate()?;
    let env = if material.needs_env_coords() {
        Some(scene.env_coords().ok_or_else(|| {
            Error::InvalidScene(format!(
                "scene '{}': the EMBM truth needs environment coordinates (s, t) on every \
                 vertex (8-number vertices, Scene::with_env_coords), and the scene has none",
                scene.name()
            ))
        })?)
    } else {
        None
    };
    let start = Instant::now();
    let (width, height) = (scene.width(), scene.height());
    let (wf, hf) = (width as f64, height as f64);
    let prepared: Vec<Prepared> = scene
        .triangles()
        .iter()
        .enumerate()
        .filter_map(|(k, t)| prepare(t, env.map(|e| &e[k]), scene.wrap(), wf, hf))
        .collect();

    // Bin triangles (in drawing order) into TILE x TILE screen tiles.
    let (tiles_x, tiles_y) = (width.div_ceil(TILE), height.div_ceil(TILE));
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); (tiles_x * tiles_y) as usize];
    for (k, t) in prepared.iter().enumerate() {
        let [x0, y0, x1, y1] = t.bbox;
        if x1 < x0 || y1 < y0 {
            continue;
        }
        let tx0 = ((x0 / TILE as f64).floor().max(0.0) as u32).min(tiles_x - 1);
        let ty0 = ((y0 / TILE as f64).floor().max(0.0) as u32).min(tiles_y - 1);
        let tx1 = ((x1 / TILE as f64).floor().max(0.0) as u32).min(tiles_x - 1);
        let ty1 = ((y1 / TILE as f64).floor().max(0.0) as u32).min(tiles_y - 1);
        for ty in ty0..=ty1 {
            for tx in tx0..=tx1 {
                bins[(ty * tiles_x + tx) as usize].push(k as u32);
            }
        }
    }

    let clear = scene.clear().map(f64::from);
    let (tw, th) = material.uv_size();
    let ctx = PixelCtx {
        material,
        wrap: scene.wrap(),
        clear,
        seed: opts.seed,
        tw,
        th,
        env_size: material.env_size(),
        sat: if opts.box_strata && material.is_plain() {
            Sat::new(&material.base, scene.wrap())
        } else {
            None
        },
    };
    let row = |j: u32| -> Vec<PixelOut> {
        let mut cands: Vec<&Prepared> = Vec::new();
        (0..width)
            .map(|i| {
                cands.clear();
                let bin = &bins[((j / TILE) * tiles_x + i / TILE) as usize];
                let (x0, y0, x1, y1) = (i as f64, j as f64, i as f64 + 1.0, j as f64 + 1.0);
                cands.extend(bin.iter().map(|&k| &prepared[k as usize]).filter(|t| {
                    t.bbox[0] <= x1 && t.bbox[2] >= x0 && t.bbox[1] <= y1 && t.bbox[3] >= y0
                }));
                render_pixel(&ctx, opts, &cands, i, j)
            })
            .collect()
    };
    #[cfg(feature = "parallel")]
    let rows: Vec<Vec<PixelOut>> = {
        use rayon::prelude::*;
        (0..height).into_par_iter().map(row).collect()
    };
    #[cfg(not(feature = "parallel"))]
    let rows: Vec<Vec<PixelOut>> = (0..height).map(row).collect();

    // Reduce in raster order so the result is deterministic.
    let count = width as usize * height as usize;
    let mut pixels = Vec::with_capacity(count);
    let mut samples = Vec::with_capacity(count);
    let mut pixel_residual = Vec::with_capacity(count);
    let mut stats = TruthStats::default();
    let mut sq = 0.0f64;
    for p in rows.iter().flatten() {
        pixels.push(p.value);
        samples.push(p.samples);
        pixel_residual.push(p.max_diff);
        sq += p.residual_sq;
        stats.total_samples += p.samples as u64;
        stats.max_samples_per_pixel = stats.max_samples_per_pixel.max(p.samples);
        stats.capped_pixels += p.capped as u64;
        stats.empty_pixels += p.empty as u64;
    }
    stats.elapsed = start.elapsed();
    Ok(Truth {
        width,
        height,
        pixels,
        samples,
        pixel_residual,
        residual: (sq / (3.0 * count as f64)).sqrt(),
        stats,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_validated() {
        assert!(TruthOptions::default().validate().is_ok());
        for bad in [
            TruthOptions {
                tolerance: 0.0,
                ..Default::default()
            },
            TruthOptions {
                min_grid: 3,
                ..Default::default()
            },
            TruthOptions {
                max_grid: 4,
                ..Default::default()
            },
            TruthOptions {
                max_grid: 8192,
                ..Default::default()
            },
            TruthOptions {
                samples_per_texel: f64::NAN,
                ..Default::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn quantize_follows_the_output_rule() {
        assert_eq!(quantize_f64(0.5), 128);
        assert_eq!(quantize_f64(-1.0), 0);
        assert_eq!(quantize_f64(f64::NAN), 0);
        assert_eq!(quantize_f64(127.49 / 255.0), 127);
        assert_eq!(quantize_f64(2.0), 255);
    }

    #[test]
    fn rebase_uses_whole_periods_and_never_clamp() {
        assert_eq!(
            rebase_shift(WrapMode::Repeat, [1e7 + 0.25, 1e7 + 1.5, 1e7]),
            1e7
        );
        assert_eq!(rebase_shift(WrapMode::Mirror, [3.5, 4.0, 5.0]), 2.0);
        assert_eq!(rebase_shift(WrapMode::Clamp, [3.5, 4.0, 5.0]), 0.0);
        assert_eq!(rebase_shift(WrapMode::Repeat, [-0.5, 0.0, 1.0]), -1.0);
    }
}
