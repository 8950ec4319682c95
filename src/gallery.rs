//! Scenes, textures and image composition for the artifact gallery
//! (`examples/gallery.rs`, `examples/filters.rs`, `tests/gallery_effects.rs`):
//! each scene is chosen so one lecture artifact is plainly visible, and the
//! same builders let the tests assert that it is.
//!
//! Geometry is built in eye space (camera at the origin looking down -z,
//! y up) as in [`crate::scenes`]; texture coordinates follow docs/scene-format.md.

use crate::error::{Error, Result};
use crate::framebuffer::Image;
use crate::sampler::{Wrap, WrapMode};
use crate::scene::{Scene, Vertex};
use crate::scenes::{grid_quads, perspective, pixel_vertex, project, quad};
use glam::{DMat4, DVec3};

/// A square turned 3 degrees on black (`tilted_square`), its corners
/// outside the image, texture coordinates all at the texture's centre
/// (a constant colour): near-horizontal and near-vertical edges, where an
/// ordered 2x2 grid has 3 levels of coverage and a rotated grid 5.
pub fn tilted_square(width: u32, height: u32) -> Result<Scene> {
    let (w, h) = (f64::from(width), f64::from(height));
    let (cx, cy, r, a) = (w / 2.0, h / 2.0, 0.6 * h, 3f64.to_radians());
    let corner = |k: f64| {
        let t = a + k * std::f64::consts::FRAC_PI_2 + std::f64::consts::FRAC_PI_4;
        pixel_vertex(cx + r * t.cos(), cy + r * t.sin(), width, height, 0.0, [0.5, 0.5])
    };
    let tris = quad(corner(0.0), corner(1.0), corner(2.0), corner(3.0));
    Scene::new("tilted_square", width, height, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], tris.to_vec())
}

/// A screen-filling quad (w = 1) showing a texture magnified: `texels_per_pixel`
/// (< 1 magnifies) texels of a `texture_size`-texel square texture per
/// pixel, the texture turned by `rotation_deg` so texel edges run oblique
/// (point sampling then shows staircases). Wrap repeat, name
/// `magnified_quad`.
pub fn magnified_quad(
    width: u32,
    height: u32,
    texels_per_pixel: f64,
    texture_size: u32,
    rotation_deg: f64,
) -> Result<Scene> {
    if !(texels_per_pixel > 0.0) || !texels_per_pixel.is_finite() || texture_size == 0 {
        return Err(Error::InvalidScene(format!(
            "magnified quad needs texels_per_pixel > 0 and a texture size (got {texels_per_pixel}, {texture_size})"
        )));
    }
    let (s, c) = rotation_deg.to_radians().sin_cos();
    let k = texels_per_pixel / f64::from(texture_size);
    let (cx, cy) = (f64::from(width) / 2.0, f64::from(height) / 2.0);
    let at = |px: f64, py: f64| {
        let (dx, dy) = (px - cx, py - cy);
        let uv = [0.5 + k * (c * dx - s * dy), 0.5 + k * (s * dx + c * dy)];
        pixel_vertex(px, py, width, height, 0.5, uv)
    };
    let (w, h) = (f64::from(width), f64::from(height));
    let tris = quad(at(0.0, 0.0), at(w, 0.0), at(w, h), at(0.0, h));
    Scene::new(
        "magnified_quad",
        width,
        height,
        Wrap::both(WrapMode::Repeat),
        [0.0, 0.0, 0.0, 1.0],
        tris.to_vec(),
    )
}

/// A floor tile in strong perspective, drawn as ONE quad (two triangles
/// split along the diagonal from the near-left to the far-right corner),
/// wholly on screen: the rectangle y = -1, x in [-0.8, 0.8], z in
/// [-1, -5.8] (three times as deep as wide) seen through a 50 degree lens
/// pitched 25 degrees down; its far edge is about 4 times as deep as its
/// near edge. uv runs 0..`repeats` across and 0..3 `repeats` along (square
/// cells; v grows towards the viewer). Affine interpolation bends its lines
/// and breaks them at the diagonal. Wrap repeat, clear dark grey, name
/// `perspective_quad`.
pub fn perspective_quad(width: u32, height: u32, repeats: f64) -> Result<Scene> {
    let mvp = perspective(50.0, f64::from(width) / f64::from(height), 0.1, 100.0)
        * DMat4::from_rotation_x(25f64.to_radians());
    let p = |x: f64, z: f64, u: f64, v: f64| {
        project(&mvp, DVec3::new(x, -1.0, z), [u * repeats, v * repeats])
    };
    let (zn, zf) = (-1.0, -5.8);
    let tris = quad(
        p(-0.8, zn, 0.0, 3.0),
        p(0.8, zn, 1.0, 3.0),
        p(0.8, zf, 1.0, 0.0),
        p(-0.8, zf, 0.0, 0.0),
    );
    Scene::new(
        "perspective_quad",
        width,
        height,
        Wrap::both(WrapMode::Repeat),
        [0.15, 0.15, 0.15, 1.0],
        tris.to_vec(),
    )
}

/// A floor to the horizon made of `columns` x `rows` cells, each split into
/// two triangles (so `2 * columns * rows` long, thin triangles when there
/// are many columns): the plane y = -1, x in [-400, 400], z from -0.6 to -400
/// (row borders spaced geometrically, so every row spans the same LOD
/// range), seen through a 60 degree lens pitched 15 degrees down (horizon about 27% down the image), turned
/// `yaw_deg` about y. uv = world (x, -z) * `uv_per_unit`. Vertices are
/// shared exactly between neighbours. Wrap repeat, clear dark blue, name
/// `tiled_floor`.
pub fn tiled_floor(
    width: u32,
    height: u32,
    columns: u32,
    rows: u32,
    yaw_deg: f64,
    uv_per_unit: f64,
) -> Result<Scene> {
    if columns == 0 || rows == 0 || !uv_per_unit.is_finite() {
        return Err(Error::InvalidScene(format!(
            "tiled floor needs columns, rows >= 1 and a finite uv scale (got {columns}, {rows}, {uv_per_unit})"
        )));
    }
    let mvp = perspective(60.0, f64::from(width) / f64::from(height), 0.1, 1000.0)
        * DMat4::from_rotation_x(15f64.to_radians())
        * DMat4::from_rotation_y(yaw_deg.to_radians());
    let (x0, x1, z0, z1) = (-400.0f64, 400.0f64, 0.6f64, 400.0f64);
    let xs: Vec<f64> =
        (0..=columns).map(|i| x0 + (x1 - x0) * f64::from(i) / f64::from(columns)).collect();
    let zs: Vec<f64> =
        (0..=rows).map(|j| -z0 * (z1 / z0).powf(f64::from(j) / f64::from(rows))).collect();
    let grid: Vec<Vec<Vertex>> = zs
        .iter()
        .map(|&z| {
            xs.iter()
                .map(|&x| project(&mvp, DVec3::new(x, -1.0, z), [x * uv_per_unit, -z * uv_per_unit]))
                .collect()
        })
        .collect();
    let tris = grid_quads(&grid);
    Scene::new(
        "tiled_floor",
        width,
        height,
        Wrap::both(WrapMode::Repeat),
        [0.05, 0.05, 0.2, 1.0],
        tris,
    )
}

/// `images` left to right, top-aligned, `gap` pixels of `gap_rgba` between
/// them (and below shorter ones).
pub fn side_by_side(images: &[Image], gap: u32, gap_rgba: [u8; 4]) -> Image {
    sheet(images, images.len().max(1), gap, gap_rgba)
}

/// `images` in a grid of `columns` (row-major, in order), each cell as
/// large as the largest image, `gap` pixels of `gap_rgba` between cells.
pub fn sheet(images: &[Image], columns: usize, gap: u32, gap_rgba: [u8; 4]) -> Image {
    let columns = columns.clamp(1, images.len().max(1));
    let rows = images.len().div_ceil(columns);
    let cw = images.iter().map(Image::width).max().unwrap_or(0);
    let ch = images.iter().map(Image::height).max().unwrap_or(0);
    let span = |n: usize, cell: u32| (n as u32 * cell + (n as u32).saturating_sub(1) * gap).max(1);
    let (w, h) = (span(columns, cw), span(rows, ch));
    let mut out = Image::filled(w, h, gap_rgba);
    for (k, img) in images.iter().enumerate() {
        let (x0, y0) = ((k % columns) as u32 * (cw + gap), (k / columns) as u32 * (ch + gap));
        blit(&mut out, img, x0, y0);
    }
    out
}

/// Copies `src` into `dst` with its top-left corner at `(x0, y0)`, cropped
/// to `dst`.
fn blit(dst: &mut Image, src: &Image, x0: u32, y0: u32) {
    let dw = dst.width() as usize;
    let (sw, sh) = (src.width() as usize, src.height() as usize);
    let cols = sw.min(dw.saturating_sub(x0 as usize));
    let rows = sh.min((dst.height() as usize).saturating_sub(y0 as usize));
    let (s, d) = (src.as_bytes(), dst.as_bytes_mut());
    for r in 0..rows {
        let from = r * sw * 4;
        let to = ((y0 as usize + r) * dw + x0 as usize) * 4;
        d[to..to + cols * 4].copy_from_slice(&s[from..from + cols * 4]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sheet_places_cells_with_gaps() {
        let a = Image::filled(2, 2, [255, 0, 0, 255]);
        let b = Image::filled(3, 1, [0, 255, 0, 255]);
        let s = side_by_side(&[a, b], 4, [0, 0, 0, 255]);
        assert_eq!((s.width(), s.height()), (2 * 3 + 4, 2));
        assert_eq!(s.pixel(0, 1), [255, 0, 0, 255]);
        assert_eq!(s.pixel(3, 0), [0, 0, 0, 255]);
        assert_eq!(s.pixel(7, 0), [0, 255, 0, 255]);
        assert_eq!(s.pixel(7, 1), [0, 0, 0, 255]);
    }

    #[test]
    fn gallery_scenes_reject_bad_parameters() {
        assert!(magnified_quad(8, 8, 0.0, 64, 0.0).is_err());
        assert!(tiled_floor(8, 8, 0, 1, 0.0, 1.0).is_err());
        assert_eq!(tiled_floor(8, 8, 5, 3, 0.0, 1.0).unwrap().triangles().len(), 30);
        assert_eq!(perspective_quad(8, 8, 1.0).unwrap().triangles().len(), 2);
    }
}
