//! From scene triangles to set-up pieces: per-triangle uv rebasing,
//! clipping, projection, fan triangulation and setup.

use super::clip::{ClipVertex, clip_triangle, guard_band};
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
}

/// Shifts `values` by a whole number of `period`s so their midrange is
/// within half a period of 0 (SCENES.md: 1 on repeat axes, 2 on mirror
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
    let u = rebase([t[0].uv[0], t[1].uv[0], t[2].uv[0]], wrap.u);
    let v = rebase([t[0].uv[1], t[1].uv[1], t[2].uv[1]], wrap.v);
    [0, 1, 2].map(|k| DVec2::new(u[k], v[k]))
}

/// Clips and sets up every triangle of `scene`, in drawing order.
pub fn prepare(scene: &Scene, interp: Interpolation, granularity: LodGranularity) -> Vec<Piece> {
    let (w, h) = (scene.width(), scene.height());
    let g = guard_band(w, h);
    let mut out = Vec::with_capacity(scene.triangles().len());
    for (index, t) in scene.triangles().iter().enumerate() {
        let uv = rebased_uv(t, scene.wrap());
        let cv: [ClipVertex; 3] =
            [0, 1, 2].map(|k| ClipVertex { pos: DVec4::from_array(t[k].clip), uv: uv[k] });
        let poly = clip_triangle(&cv, g);
        let verts = poly.vertices();
        if verts.len() < 3 {
            continue;
        }
        let screen: Vec<ScreenVertex> = verts.iter().map(|v| ScreenVertex::project(v, w, h)).collect();
        let first = out.len();
        for k in 1..screen.len() - 1 {
            if let Some(setup) = TriangleSetup::new([screen[0], screen[k], screen[k + 1]], w, h, index as u32) {
                out.push(Piece { setup, triangle_derivatives: None });
            }
        }
        if granularity == LodGranularity::Triangle && out.len() > first {
            // One LOD for the whole input triangle: derivatives at the
            // centroid of its visible polygon.
            let c = screen.iter().map(|s| s.exact).sum::<DVec2>() / screen.len() as f64;
            let d = out[first].setup.uv_and_derivatives(interp, c.x, c.y);
            for p in &mut out[first..] {
                p.triangle_derivatives = Some((d.duv_dx, d.duv_dy));
            }
        }
    }
    out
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
}
