//! Building scenes in code: a perspective camera, a look-at view, and
//! vertices, quads and floors in the clip space a [`Scene`](crate::Scene) stores.
//!
//! Conventions are OpenGL's: eye space looks down -z with y up; clip w is
//! -z_eye; the view volume is `-w <= x, y, z <= w`. Texture coordinates
//! follow the scene format (`docs/scene-format.md`): u grows right across
//! the image file, v grows down its rows.
//!
//! ```
//! use texrast::camera::{floor, look_at, perspective};
//! use texrast::glam::DVec3;
//! use texrast::*;
//!
//! // A floor at y = 0 seen from 1 unit up, looking towards -z.
//! let (width, height) = (64, 48);
//! let view = look_at(DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 0.0, -10.0), DVec3::Y);
//! let mvp = perspective(60.0, 64.0 / 48.0, 0.1, 1000.0) * view;
//! let tris = floor(&mvp, 0.0, 50.0, &[-0.5, -5.0, -100.0], 0.25);
//! let scene = Scene::new("floor", width, height, Wrap::both(WrapMode::Repeat), [0.0, 0.0, 0.0, 1.0], tris)?;
//!
//! let mut tex = Texture::from_fn(8, 8, ColorEncoding::Linear, |x, y| {
//!     if (x + y) % 2 == 0 { [255, 255, 255, 255] } else { [0, 0, 0, 255] }
//! })?;
//! tex.build_mips();
//! let image = render(&scene, &tex, &RenderOptions::with_mode(FilterMode::Trilinear), 1)?;
//! assert_eq!(image.pixel(0, 0), [0, 0, 0, 255], "the sky above the horizon is the clear colour");
//! assert_ne!(image.pixel(32, 47), [0, 0, 0, 255], "the bottom row is floor");
//! # Ok::<(), texrast::Error>(())
//! ```

use crate::scene::{Triangle, Vertex};
use glam::{DMat4, DVec3, DVec4};

/// The OpenGL perspective projection (gluPerspective): vertical field of
/// view `fovy_deg` in degrees, `aspect` = width / height, clip planes at
/// eye-space distances `near` and `far`. Eye space looks down -z; clip
/// w = -z_eye.
///
/// ```
/// use texrast::camera::perspective;
/// use texrast::glam::DVec4;
/// let p = perspective(90.0, 1.0, 1.0, 10.0);
/// // A point on the near plane maps to ndc z = -1, on the far plane to +1.
/// let near = p * DVec4::new(0.0, 0.0, -1.0, 1.0);
/// let far = p * DVec4::new(0.0, 0.0, -10.0, 1.0);
/// assert!((near.z / near.w + 1.0).abs() < 1e-12 && (far.z / far.w - 1.0).abs() < 1e-12);
/// ```
pub fn perspective(fovy_deg: f64, aspect: f64, near: f64, far: f64) -> DMat4 {
    let f = 1.0 / (fovy_deg.to_radians() / 2.0).tan();
    DMat4::from_cols(
        DVec4::new(f / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, f, 0.0, 0.0),
        DVec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        DVec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    )
}

/// The view matrix of a camera at `eye` looking at `target` with `up`
/// pointing up (gluLookAt; right-handed, the camera looks down its -z).
/// `up` must not be parallel to the view direction.
///
/// ```
/// use texrast::camera::look_at;
/// use texrast::glam::{DVec3, DVec4};
/// let view = look_at(DVec3::new(0.0, 2.0, 5.0), DVec3::new(0.0, 2.0, 0.0), DVec3::Y);
/// // The target lands on the eye's -z axis, 5 units away.
/// let t = view * DVec4::new(0.0, 2.0, 0.0, 1.0);
/// assert!((t - DVec4::new(0.0, 0.0, -5.0, 1.0)).length() < 1e-12);
/// ```
pub fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> DMat4 {
    // Camera basis: f forward, s right, u up (gluLookAt).
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// A vertex at the eye- or world-space point `p` seen through `mvp`, with
/// texture coordinates `uv`.
///
/// ```
/// use texrast::camera::{perspective, project};
/// use texrast::glam::DVec3;
/// let v = project(&perspective(90.0, 1.0, 0.1, 100.0), DVec3::new(0.0, 0.0, -2.0), [0.5, 0.5]);
/// assert_eq!(v.clip[3], 2.0); // w = distance in front of the eye
/// ```
pub fn project(mvp: &DMat4, p: DVec3, uv: [f64; 2]) -> Vertex {
    let c = *mvp * p.extend(1.0);
    Vertex { clip: c.to_array(), uv }
}

/// A vertex at pixel position `(px, py)` (y down, pixel centres at +0.5) of
/// a `width` x `height` target at depth `ndc_z`, with w = 1: for 2D,
/// screen-aligned geometry.
///
/// ```
/// use texrast::camera::pixel_vertex;
/// let v = pixel_vertex(0.0, 0.0, 640, 480, 0.0, [0.0, 0.0]);
/// assert_eq!(v.clip, [-1.0, 1.0, 0.0, 1.0]); // the top-left corner
/// ```
pub fn pixel_vertex(px: f64, py: f64, width: u32, height: u32, ndc_z: f64, uv: [f64; 2]) -> Vertex {
    let x = px / f64::from(width) * 2.0 - 1.0;
    let y = 1.0 - py / f64::from(height) * 2.0;
    Vertex { clip: [x, y, ndc_z, 1.0], uv }
}

/// The two triangles `[a, b, c]`, `[a, c, d]` of the quad `a b c d` (corners
/// in order around it, either winding).
///
/// ```
/// use texrast::camera::{pixel_vertex, quad};
/// let v = |x, y, u, w| pixel_vertex(x, y, 4, 4, 0.0, [u, w]);
/// // A full-screen quad with the whole texture once across it.
/// let tris = quad(v(0.0, 0.0, 0.0, 0.0), v(4.0, 0.0, 1.0, 0.0), v(4.0, 4.0, 1.0, 1.0), v(0.0, 4.0, 0.0, 1.0));
/// assert_eq!(tris.len(), 2);
/// ```
pub fn quad(a: Vertex, b: Vertex, c: Vertex, d: Vertex) -> [Triangle; 2] {
    [[a, b, c], [a, c, d]]
}

/// The quads between consecutive rows of a vertex grid (`rows[r][c]`), two
/// triangles each, row by row (a row longer than its neighbour has its
/// extra vertices left out).
pub fn grid_quads(rows: &[Vec<Vertex>]) -> Vec<Triangle> {
    let mut tris = Vec::with_capacity(2 * rows.len().saturating_sub(1) * rows.first().map_or(0, |r| r.len().saturating_sub(1)));
    for pair in rows.windows(2) {
        let (near, far) = (&pair[0], &pair[1]);
        for i in 0..near.len().min(far.len()).saturating_sub(1) {
            tris.extend(quad(near[i], near[i + 1], far[i + 1], far[i]));
        }
    }
    tris
}

/// A floor: the plane at height `y` from x = -`half_width` to +`half_width`,
/// cut at the depths `zs` (world z, e.g. `[-0.5, -5.0, -100.0]`) into strips
/// of two triangles each (long strips near the horizon keep clip-space
/// numbers moderate), seen through `mvp`. Texture coordinates are world
/// `(x, -z) * uv_per_unit`, so with wrap repeat the texture tiles the floor
/// once per `1 / uv_per_unit` units. Fewer than two depths give no
/// triangles.
pub fn floor(mvp: &DMat4, y: f64, half_width: f64, zs: &[f64], uv_per_unit: f64) -> Vec<Triangle> {
    let x = half_width;
    let mut tris = Vec::with_capacity(2 * zs.len().saturating_sub(1));
    for pair in zs.windows(2) {
        let (z0, z1) = (pair[0], pair[1]);
        let p = [(-x, z0), (x, z0), (x, z1), (-x, z1)]
            .map(|(px, pz)| project(mvp, DVec3::new(px, y, pz), [px * uv_per_unit, -pz * uv_per_unit]));
        tris.extend(quad(p[0], p[1], p[2], p[3]));
    }
    tris
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_has_two_triangles_per_strip_and_uv_from_world_position() {
        let mvp = perspective(70.0, 1.0, 0.1, 1000.0);
        let tris = floor(&mvp, -1.0, 300.0, &[-0.5, -3.0, -15.0], 0.5);
        assert_eq!(tris.len(), 4);
        // First corner: world (-300, -1, -0.5) -> uv (-150, 0.25).
        assert_eq!(tris[0][0].uv, [-150.0, 0.25]);
        assert!(floor(&mvp, -1.0, 300.0, &[-0.5], 0.5).is_empty());
    }

    #[test]
    fn look_at_from_origin_down_minus_z_is_the_identity() {
        let view = look_at(DVec3::ZERO, DVec3::new(0.0, 0.0, -1.0), DVec3::Y);
        assert!(view.abs_diff_eq(DMat4::IDENTITY, 1e-12));
    }
}
