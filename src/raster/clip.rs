//! Homogeneous clipping (Sutherland-Hodgman in clip space, f64).
//!
//! Planes: near `z >= -w`, far `z <= w` (GL 4.6 section 13.7), and four
//! guard-band planes `|x|, |y| <= G w`. The guard band is what keeps
//! fixed-point edge products inside i64 (see [`guard_band`]); together
//! with near and far it implies `w >= 0`, and a polygon whose vertices all
//! have `w <= 0` is dropped, so nothing with `w <= 0` reaches the divide.

use glam::{DVec2, DVec4};

/// A vertex being clipped: clip-space position and (rebased) uv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipVertex {
    /// Clip-space position.
    pub pos: DVec4,
    /// Texture coordinates, already rebased by whole periods.
    pub uv: DVec2,
    /// Environment-map coordinates (EMBM), rebased as uv; zero without.
    pub st: DVec2,
}

/// The most vertices a triangle can have after seven planes.
pub const MAX_CLIPPED: usize = 3 + 6;

/// A clipped convex polygon (at most [`MAX_CLIPPED`] vertices).
#[derive(Debug, Clone, Copy)]
pub struct Polygon {
    verts: [ClipVertex; MAX_CLIPPED + 1],
    len: usize,
}

impl Polygon {
    fn empty() -> Self {
        let z = ClipVertex { pos: DVec4::ZERO, uv: DVec2::ZERO, st: DVec2::ZERO };
        Self { verts: [z; MAX_CLIPPED + 1], len: 0 }
    }

    fn push(&mut self, v: ClipVertex) {
        if self.len < self.verts.len() {
            self.verts[self.len] = v;
            self.len += 1;
        }
    }

    /// The vertices in order.
    pub fn vertices(&self) -> &[ClipVertex] {
        &self.verts[..self.len]
    }
}

/// The largest pixel coordinate magnitude after clipping: 2^21 pixels.
/// With 8 sub-pixel bits a coordinate is below 2^29, an edge delta below
/// 2^30, an edge product below 2^60 and a sum of two below 2^61 < 2^63.
pub const MAX_PIXEL_COORD: f64 = (1u64 << 21) as f64;

/// The guard-band factor G for a target of `width x height`: clip-space
/// `|x| <= G w` keeps pixel coordinates within [`MAX_PIXEL_COORD`].
pub fn guard_band(width: u32, height: u32) -> f64 {
    let side = width.max(height) as f64;
    // px = (ndc + 1) / 2 * side <= (G + 1) / 2 * side <= MAX_PIXEL_COORD.
    2.0 * MAX_PIXEL_COORD / side - 1.0
}

/// Signed distances of `p` to the seven planes (inside when >= 0).
#[inline]
fn distances(p: DVec4, g: f64) -> [f64; 7] {
    [
        p.z + p.w,     // near
        p.w - p.z,     // far
        g * p.w - p.x, // right guard
        g * p.w + p.x, // left guard
        g * p.w - p.y, // top guard
        g * p.w + p.y, // bottom guard
        p.w,           // w >= 0 (implied by near and far; kept for w = 0 exactly)
    ]
}

/// Clips triangle `tri` against near, far and the guard band `g`.
pub fn clip_triangle(tri: &[ClipVertex; 3], g: f64) -> Polygon {
    let mut poly = Polygon::empty();
    // Trivial accept: all vertices inside every plane (the common case).
    let d: [[f64; 7]; 3] = [distances(tri[0].pos, g), distances(tri[1].pos, g), distances(tri[2].pos, g)];
    if d.iter().all(|dv| dv.iter().all(|&x| x >= 0.0)) {
        for v in tri {
            poly.push(*v);
        }
        return poly;
    }
    for v in tri {
        poly.push(*v);
    }
    for plane in 0..7 {
        if poly.len == 0 {
            break;
        }
        let mut out = Polygon::empty();
        let n = poly.len;
        for i in 0..n {
            let a = poly.verts[i];
            let b = poly.verts[(i + 1) % n];
            let da = distances(a.pos, g)[plane];
            let db = distances(b.pos, g)[plane];
            if da >= 0.0 {
                out.push(a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                // Intersection parameter from the inside vertex, so the
                // computed point is the same whichever edge direction.
                let (p, q, dp, dq) = if da >= 0.0 { (a, b, da, db) } else { (b, a, db, da) };
                let t = dp / (dp - dq);
                out.push(ClipVertex { pos: p.pos.lerp(q.pos, t), uv: p.uv.lerp(q.uv, t), st: p.st.lerp(q.st, t) });
            }
        }
        poly = out;
    }
    // Points exactly at w = 0 can only survive as a degenerate polygon.
    if poly.vertices().iter().any(|v| !(v.pos.w > 0.0)) {
        poly.len = 0;
    }
    poly
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64, w: f64) -> ClipVertex {
        ClipVertex { pos: DVec4::new(x, y, z, w), uv: DVec2::new(x, y), st: DVec2::ZERO }
    }

    #[test]
    fn inside_triangle_is_unchanged() {
        let t = [v(0.0, 0.0, 0.0, 1.0), v(1.0, 0.0, 0.0, 1.0), v(0.0, 1.0, 0.0, 1.0)];
        assert_eq!(clip_triangle(&t, 100.0).vertices(), &t);
    }

    #[test]
    fn triangle_behind_the_eye_is_clipped_to_its_visible_part() {
        // One vertex behind the eye (w < 0), two in front.
        let t = [v(0.0, 0.0, -2.0, -1.0), v(1.0, 0.0, 0.5, 1.0), v(0.0, 1.0, 0.5, 1.0)];
        let p = clip_triangle(&t, 100.0);
        assert_eq!(p.vertices().len(), 4);
        for q in p.vertices() {
            assert!(q.pos.w > 0.0 && q.pos.z >= -q.pos.w - 1e-12 && q.pos.z <= q.pos.w + 1e-12);
        }
    }

    #[test]
    fn triangle_entirely_behind_is_dropped() {
        let t = [v(0.0, 0.0, 2.0, -1.0), v(1.0, 0.0, 2.0, -1.0), v(0.0, 1.0, 2.0, -1.0)];
        assert!(clip_triangle(&t, 100.0).vertices().is_empty());
    }

    #[test]
    fn guard_band_bounds_pixel_coordinates() {
        let g = guard_band(1024, 768);
        let t = [v(-1e9, 0.0, 0.0, 1.0), v(1e9, 0.0, 0.0, 1.0), v(0.0, 1e9, 0.0, 1.0)];
        for q in clip_triangle(&t, g).vertices() {
            let px = (q.pos.x / q.pos.w + 1.0) / 2.0 * 1024.0;
            assert!(px.abs() <= MAX_PIXEL_COORD + 1.0, "{px}");
        }
    }
}
