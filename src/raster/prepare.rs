//! From scene triangles to set-up pieces: per-triangle uv rebasing,
//! clipping, projection, fan triangulation and setup.

use super::clip::{ClipVertex, MAX_CLIPPED, MAX_PIXEL_COORD, clip_triangle, guard_band};
use super::interpolate::{Interpolation, LodGranularity};
use super::setup::{ScreenVertex, TriangleSetup};
use crate::sampler::{Wrap, WrapMode};
use crate::scene::{Scene, Triangle};
use glam::{DVec2, DVec4};

/// A set-up triangle piece and, for triangle granularity, the derivatives
/// shared by every pixel of its input triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// The setup.
    pub setup: TriangleSetup,
    /// Per-triangle `(d uv/dx, d uv/dy)` when the LOD is per triangle.
    pub triangle_derivatives: Option<(DVec2, DVec2)>,
    /// The same for the environment coordinates (EMBM).
    pub env_triangle_derivatives: Option<(DVec2, DVec2)>,
}

impl Piece {
    /// The piece whose texture coordinates are its environment
    /// coordinates ([`TriangleSetup::env_view`]); `None` without them.
    #[inline]
    pub fn env_view(&self) -> Option<Self> {
        Some(Self {
            setup: self.setup.env_view()?,
            triangle_derivatives: self.env_triangle_derivatives,
            env_triangle_derivatives: None,
        })
    }
}

/// Shifts `values` by a whole number of `period`s so their midrange is
/// within half a period of 0 (docs/scene-format.md: 1 on repeat axes, 2 on mirror
/// axes, never on clamp axes). Sampling is periodic with that period, so
/// the image is unchanged while f32 keeps its digits for the fraction.
pub fn rebase(values: [f64; 3], mode: WrapMode) -> [f64; 3] {
    let Some(p) = mode.period() else { return values };
    let lo = values[0].min(values[1]).min(values[2]);
    let hi = values[0].max(values[1]).max(values[2]);
    let k = (0.5 * (lo + hi) / p).round();
    values.map(|x| x - k * p)
}

/// The rebased uv of a triangle's vertices.
pub fn rebased_uv(t: &Triangle, wrap: Wrap) -> [DVec2; 3] {
    rebased_pairs([t[0].uv, t[1].uv, t[2].uv], wrap)
}

/// Three coordinate pairs (uv, or EMBM's st) rebased per axis.
pub fn rebased_pairs(c: [[f64; 2]; 3], wrap: Wrap) -> [DVec2; 3] {
    let u = rebase([c[0][0], c[1][0], c[2][0]], wrap.u);
    let v = rebase([c[0][1], c[1][1], c[2][1]], wrap.v);
    [0, 1, 2].map(|k| DVec2::new(u[k], v[k]))
}

/// `2^k` for `k` in `-1022..=1023`, exactly.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((1023 + k.clamp(-1022, 1023)) as u64) << 52)
}

/// Scales a triangle's clip coordinates by one power of two so the largest
/// magnitude lies in `[1, 2)`. Homogeneous coordinates of a whole triangle
/// may be scaled by any positive factor without changing the image (the
/// projection, the clip distances' signs and the perspective weights are
/// invariant), and a power of two is exact in f64, so ordinary triangles
/// render bit-identically, while tiny ones (w of 1e-310, a denormal) no
/// longer overflow `1 / w` and huge ones keep headroom.
pub fn normalize_clip(p: [DVec4; 3]) -> [DVec4; 3] {
    let m = p.iter().map(|v| v.abs().max_element()).fold(0.0, f64::max);
    if !(m > 0.0) || !m.is_finite() {
        return p;
    }
    // Exponent of m (denormals included: log2 is exact enough to pick k
    // within one, and the result is only required to be near 1).
    let e = m.log2().floor() as i32;
    // Two factors so that 2^-e never overflows for denormal m.
    let (a, b) = (-e / 2, -e - (-e / 2));
    p.map(|v| v * pow2(a) * pow2(b))
}

/// Clips and sets up every triangle of `scene`, in drawing order.
pub fn prepare(scene: &Scene, interp: Interpolation, granularity: LodGranularity) -> Vec<Piece> {
    prepare_range(scene, 0..scene.triangles().len(), interp, granularity)
}

/// [`prepare`] for the triangles `range` of `scene` (their indices in
/// the scene kept as the pieces' sources): ranges prepared apart and
/// concatenated in order give exactly `prepare`'s pieces, which is how the
/// renderer splits the work across its workers.
pub fn prepare_range(
    scene: &Scene,
    range: std::ops::Range<usize>,
    interp: Interpolation,
    granularity: LodGranularity,
) -> Vec<Piece> {
    let target = Target { width: scene.width(), height: scene.height(), touching: false };
    prepare_range_on(scene, range, interp, granularity, target)
}

/// The target pieces are set up for: its size in pixels (a supersampled
/// render's virtual size differs from the scene's) and which triangles
/// are kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Target {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Keep every triangle touching a pixel square, with boxes of the
    /// squares ([`TriangleSetup::new_touching`]), for sample patterns off
    /// the centre; otherwise only those covering a pixel centre.
    pub touching: bool,
}

/// [`prepare_range`] onto `target`.
pub fn prepare_range_on(
    scene: &Scene,
    range: std::ops::Range<usize>,
    interp: Interpolation,
    granularity: LodGranularity,
    target: Target,
) -> Vec<Piece> {
    let mut out = Vec::with_capacity(range.len());
    prepare_range_into(scene, range, interp, granularity, target, &mut out);
    out
}

/// [`prepare_range_on`] appended to `out` (a serial render's one buffer,
/// reused from frame to frame, so no piece is copied after its setup).
pub(crate) fn prepare_range_into(
    scene: &Scene,
    range: std::ops::Range<usize>,
    interp: Interpolation,
    granularity: LodGranularity,
    target: Target,
    out: &mut Vec<Piece>,
) {
    let (w, h) = (target.width, target.height);
    let g = guard_band(w, h);
    let triangles = scene.triangles().get(range.clone()).unwrap_or_default();
    let env = scene.env_coords();
    for (index, t) in range.zip(triangles) {
        let uv = rebased_uv(t, scene.wrap());
        let st = env.and_then(|e| e.get(index)).map(|e| rebased_pairs(*e, scene.wrap()));
        let pos = normalize_clip([0, 1, 2].map(|k| DVec4::from_array(t[k].clip)));
        let cv: [ClipVertex; 3] =
            [0, 1, 2].map(|k| ClipVertex { pos: pos[k], uv: uv[k], st: st.map_or(DVec2::ZERO, |s| s[k]) });
        let poly = clip_triangle(&cv, g);
        let verts = poly.vertices();
        if verts.len() < 3 {
            continue;
        }
        let mut projected = [ScreenVertex::default(); MAX_CLIPPED + 1];
        for (s, v) in projected.iter_mut().zip(verts) {
            *s = ScreenVertex::project(v, w, h);
        }
        let screen = &projected[..verts.len()];
        // A clipped vertex arbitrarily close to the eye point (w -> 0 with
        // x, y, z -> 0) can still project to a non-finite or out-of-band
        // position; such a polygon has no usable extent, and letting it through
        // would overflow the fixed-point setup.
        let limit = 2.0 * MAX_PIXEL_COORD;
        if !screen.iter().all(|s| s.exact.is_finite() && s.exact.abs().max_element() <= limit && s.inv_w.is_finite()) {
            continue;
        }
        let first = out.len();
        for k in 1..screen.len() - 1 {
            let v = [screen[0], screen[k], screen[k + 1]];
            let setup = if target.touching {
                TriangleSetup::new_touching(v, w, h, index as u32)
            } else {
                TriangleSetup::new(v, w, h, index as u32)
            };
            if let Some(setup) = setup {
                let setup = if st.is_some() { setup.with_env(&v) } else { setup };
                out.push(Piece { setup, triangle_derivatives: None, env_triangle_derivatives: None });
            }
        }
        if granularity == LodGranularity::Triangle && out.len() > first {
            // One LOD for the whole input triangle: derivatives at the
            // centroid of its visible polygon.
            let c = screen.iter().map(|s| s.exact).sum::<DVec2>() / screen.len() as f64;
            let d = out[first].setup.uv_and_derivatives(interp, c.x, c.y);
            let e = out[first].setup.env_view().map(|s| s.uv_and_derivatives(interp, c.x, c.y));
            for p in &mut out[first..] {
                p.triangle_derivatives = Some((d.duv_dx, d.duv_dy));
                p.env_triangle_derivatives = e.map(|e| (e.duv_dx, e.duv_dy));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rebase_moves_by_whole_periods_only_on_periodic_axes() {
        let r = rebase([1e7 + 0.25, 1e7 + 0.5, 1e7 + 2.0], WrapMode::Repeat);
        assert_eq!(r, [0.25 - 1.0, 0.5 - 1.0, 1.0]);
        let m = rebase([7.5, 8.5, 8.0], WrapMode::Mirror);
        assert_eq!(m, [-0.5, 0.5, 0.0]);
        assert_eq!(rebase([5.0, 6.0, 7.0], WrapMode::Clamp), [5.0, 6.0, 7.0]);
    }

    fn scene_scaled(scale: f64) -> Scene {
        let v = |x: f64, y: f64, w: f64| {
            crate::scene::Vertex { clip: [x * w * scale, y * w * scale, 0.0, w * scale], uv: [x, y] }
        };
        let t = [v(-0.9, -0.8, 1.0), v(0.9, -0.7, 3.0), v(0.1, 0.9, 7.0)];
        Scene::new("s", 32, 32, crate::sampler::Wrap::both(WrapMode::Repeat), [0.0; 4], vec![t]).unwrap()
    }

    #[test]
    fn denormal_clip_coordinates_set_up_like_ordinary_ones() {
        // Before normalisation, 1 / 1e-310 = inf made the fixed-point
        // positions saturate and the area product overflow (a panic with
        // overflow checks).
        let base = prepare(&scene_scaled(1.0), Interpolation::Perspective, LodGranularity::Pixel);
        for s in [1e-310, 1e-300, 1e-30, 1e30] {
            let p = prepare(&scene_scaled(s), Interpolation::Perspective, LodGranularity::Pixel);
            assert_eq!(p.len(), base.len(), "scale {s}");
            for (a, b) in p.iter().zip(&base) {
                assert_eq!(a.setup.edges, b.setup.edges, "scale {s}");
                assert_eq!(a.setup.bbox, b.setup.bbox, "scale {s}");
                let (x, y) = (10.5, 12.5);
                let (ua, ub) = (a.setup.uv_at(Interpolation::Perspective, x, y), b.setup.uv_at(Interpolation::Perspective, x, y));
                assert!((ua - ub).abs().max_element() < 1e-12, "scale {s}: {ua} {ub}");
            }
        }
    }

    #[test]
    fn ranges_prepared_apart_concatenate_to_the_whole_scene() {
        let scene = crate::scenes::tunnel(64, 48, 12, 5, 10.0).unwrap();
        let n = scene.triangles().len();
        let whole = prepare(&scene, Interpolation::Perspective, LodGranularity::Triangle);
        assert!(whole.len() > 10);
        for chunk in [1, 7, 64, n] {
            let parts: Vec<Piece> = (0..n.div_ceil(chunk))
                .flat_map(|c| {
                    let r = c * chunk..n.min((c + 1) * chunk);
                    prepare_range(&scene, r, Interpolation::Perspective, LodGranularity::Triangle)
                })
                .collect();
            assert_eq!(parts, whole, "chunks of {chunk}");
        }
        assert!(prepare_range(&scene, n..n + 5, Interpolation::Perspective, LodGranularity::Pixel).is_empty());
    }

    #[test]
    fn power_of_two_normalisation_is_exact_on_ordinary_triangles() {
        let p = [DVec4::new(0.3, -0.7, 0.1, 1.5), DVec4::new(2.0, 1.0, 0.5, 3.0), DVec4::new(-1.0, 0.2, 0.9, 0.75)];
        let n = normalize_clip(p);
        for k in 0..3 {
            // Scaled by exactly 1/2: every component halves exactly.
            assert_eq!(n[k] * 2.0, p[k]);
        }
    }
}
