//! Test fixtures: procedural textures and scenes shared by this crate's
//! tests, benches, report and gallery (`examples/make_scenes.rs` writes them
//! as files). Hidden from the documentation and not a stable interface; to
//! build scenes in your own code use [`crate::camera`].
//!
//! Geometry is built in eye space (camera at the origin looking down -z,
//! y up, OpenGL convention) and projected with [`perspective`] to the clip
//! coordinates a scene stores. Texture coordinates follow
//! docs/scene-format.md: u grows right across the image file, v grows down
//! its rows.

use crate::error::{Error, Result, check_finite};
use crate::sampler::{Wrap, WrapMode};
use crate::scene::{Scene, Vertex};
use crate::texture::{ColorEncoding, Texture, TextureSize};
use glam::{DMat4, DVec3};

pub use crate::camera::{grid_quads, perspective, pixel_vertex, project, quad};
use std::f64::consts::TAU;

/// Opaque white, RGBA8.
const WHITE: [u8; 4] = [255, 255, 255, 255];
/// Opaque black, RGBA8.
const BLACK: [u8; 4] = [0, 0, 0, 255];

/// A black-and-white checkerboard of `cells` x `cells` squares (cell
/// `(i, j)` white when `i + j` is even, so texel (0, 0) is white); cell
/// borders fall at `floor(k * size / cells)` so NPOT sizes work too.
/// `cells` 0 counts as 1.
pub fn checker(width: u32, height: u32, cells: u32) -> Result<Texture> {
    let cells = u64::from(cells.max(1));
    let (w, h) = (u64::from(width.max(1)), u64::from(height.max(1)));
    Texture::from_fn(width, height, ColorEncoding::Linear, |x, y| {
        let (i, j) = (u64::from(x) * cells / w, u64::from(y) * cells / h);
        if (i + j) % 2 == 0 { WHITE } else { BLACK }
    })
}

/// The texel of `grid_texture` at column `x`, row `y` of a `w` x `h` image.
fn grid_texel(x: u32, y: u32, w: u32, h: u32) -> [u8; 4] {
    if x.is_multiple_of(10) || y.is_multiple_of(10) {
        return WHITE;
    }
    let r = u64::from(x) * 255 / u64::from(w.saturating_sub(1).max(1));
    let g = u64::from(y) * 255 / u64::from(h.saturating_sub(1).max(1));
    let b = ((x + y) / 7) % 2 * 200 + 30;
    [r.min(255) as u8, g.min(255) as u8, b as u8, 255]
}

/// The peers' grid texture (`make_examples.py` `grid_texture`): red ramps
/// left to right, green top to bottom, blue in diagonal stripes 7 texels
/// wide (30 or 230), white lines on every 10th column and row. Easy to read
/// when a convention is wrong (flipped v, half-texel shifts, wrap).
pub fn grid_texture(width: u32, height: u32) -> Result<Texture> {
    Texture::from_fn(width, height, ColorEncoding::Linear, |x, y| {
        grid_texel(x, y, width, height)
    })
}

/// RGBA16 data (`width * height * 4` values, row 0 first) of a smooth
/// ramp: red left to right, green top to bottom, blue along the diagonal,
/// alpha opaque. Its steps are far below 1/255, so 8-bit storage bands.
pub fn ramp16_data(width: u32, height: u32) -> Vec<u16> {
    let (w, h) = (
        f64::from(width.saturating_sub(1).max(1)),
        f64::from(height.saturating_sub(1).max(1)),
    );
    let q = |t: f64| (t.clamp(0.0, 1.0) * 65535.0).round() as u16;
    let mut out = Vec::with_capacity(width as usize * height as usize * 4);
    for y in 0..height {
        for x in 0..width {
            let (s, t) = (f64::from(x) / w, f64::from(y) / h);
            out.extend([q(s), q(t), q(0.5 * (s + t)), u16::MAX]);
        }
    }
    out
}

/// The texture of [`ramp16_data`] (16-bit level 0 kept for the mip chain).
pub fn ramp16_texture(width: u32, height: u32) -> Result<Texture> {
    Texture::from_rgba16(
        width,
        height,
        &ramp16_data(width, height),
        ColorEncoding::Linear,
    )
}

/// Level 0 of `texture` as RGBA8 bytes, row 0 first (for writing PNGs).
pub fn rgba8_bytes(texture: &Texture) -> Vec<u8> {
    texture.levels().first().map_or_else(Vec::new, |l| {
        l.texels().iter().flat_map(|t| t.to_le_bytes()).collect()
    })
}

/// `scene` under another name (environment coordinates kept).
pub fn renamed(scene: &Scene, name: &str) -> Result<Scene> {
    let s = Scene::new(
        name,
        scene.width(),
        scene.height(),
        scene.wrap(),
        scene.clear(),
        scene.triangles().to_vec(),
    )?;
    keep_env(s, scene.env_coords(), |st| st)
}

/// `scene` with environment coordinates `env` mapped by `f`, if any.
fn keep_env(scene: Scene, env: Option<&[[[f64; 2]; 3]]>, f: impl Fn([f64; 2]) -> [f64; 2]) -> Result<Scene> {
    match env {
        Some(e) => scene.with_env_coords(e.iter().map(|t| t.map(&f)).collect()),
        None => Ok(scene),
    }
}

/// `scene` with every texture coordinate shifted by `offset` (e.g. whole
/// periods, to check that rebasing makes 1e7 periods render like 0).
pub fn shift_uv(scene: &Scene, offset: [f64; 2]) -> Result<Scene> {
    map_vertices(scene, |v| Vertex { clip: v.clip, uv: [v.uv[0] + offset[0], v.uv[1] + offset[1]] })
}

/// `scene` with every vertex number rounded to `digits` significant decimal
/// digits (1..=17), so files written from it stay small. Equal inputs round
/// equally, so shared vertices stay shared (watertightness is kept).
pub fn round_significant(scene: &Scene, digits: usize) -> Result<Scene> {
    let digits = digits.clamp(1, 17);
    let round = |x: f64| format!("{:.*e}", digits - 1, x).parse::<f64>().unwrap_or(x);
    map_all(scene, |v| Vertex { clip: v.clip.map(round), uv: v.uv.map(round) }, |st| st.map(round))
}

/// `scene` with `f` applied to every vertex (re-validated by `Scene::new`;
/// environment coordinates kept as they are).
fn map_vertices(scene: &Scene, f: impl Fn(Vertex) -> Vertex) -> Result<Scene> {
    map_all(scene, f, |st| st)
}

/// `scene` with `f` applied to every vertex and `g` to every environment
/// coordinate pair.
fn map_all(scene: &Scene, f: impl Fn(Vertex) -> Vertex, g: impl Fn([f64; 2]) -> [f64; 2]) -> Result<Scene> {
    let tris = scene.triangles().iter().map(|t| t.map(&f)).collect();
    let s = Scene::new(scene.name(), scene.width(), scene.height(), scene.wrap(), scene.clear(), tris)?;
    keep_env(s, scene.env_coords(), g)
}

/// A screen-aligned quad covering a `width` x `height` target at
/// `texels_per_pixel` texels of a `texture`-sized image per pixel on both
/// axes (1.0: each pixel centre on a texel centre; below 1: magnified),
/// with `uv_origin` at the top-left corner. At one texel per pixel on a
/// 256x192 texture with clamp this is the peers' `texel_grid`. Name
/// `textured_quad`, depth ndc 0.5, clear black.
pub fn textured_quad(
    width: u32,
    height: u32,
    texels_per_pixel: f64,
    texture: TextureSize,
    wrap: Wrap,
    uv_origin: [f64; 2],
) -> Result<Scene> {
    let su = f64::from(width) * texels_per_pixel / f64::from(texture.width());
    let sv = f64::from(height) * texels_per_pixel / f64::from(texture.height());
    let [u0, v0] = uv_origin;
    let v = |x: f64, y: f64, u: f64, v: f64| Vertex {
        clip: [x, y, 0.5, 1.0],
        uv: [u, v],
    };
    let tris = quad(
        v(-1.0, 1.0, u0, v0),
        v(1.0, 1.0, u0 + su, v0),
        v(1.0, -1.0, u0 + su, v0 + sv),
        v(-1.0, -1.0, u0, v0 + sv),
    );
    Scene::new(
        "textured_quad",
        width,
        height,
        wrap,
        [0.0, 0.0, 0.0, 1.0],
        tris.to_vec(),
    )
}

/// The peers' `floor_grid` floor (`make_examples.py`): the plane y = -1
/// from z = -0.5 to z = -400, 600 units wide, seen through a 70 degree
/// lens (near 0.1, far 1000) turned `yaw_deg` about y, in 8 triangles whose
/// rows meet at z = -3, -15, -60. Texture coordinates are world x and -z
/// times `uv_per_unit`; wrap repeat, clear grey 0.1. `floor_plane(640, 480,
/// 25.0, 0.5)` is `floor_grid` (named `floor_plane`). Strong minification
/// and anisotropy towards the horizon.
pub fn floor_plane(width: u32, height: u32, yaw_deg: f64, uv_per_unit: f64) -> Result<Scene> {
    let mvp = perspective(70.0, f64::from(width) / f64::from(height), 0.1, 1000.0)
        * DMat4::from_rotation_y(yaw_deg.to_radians());
    let tris = crate::camera::floor(&mvp, -1.0, 300.0, &[-0.5, -3.0, -15.0, -60.0, -400.0], uv_per_unit);
    Scene::new(
        "floor_plane",
        width,
        height,
        Wrap::both(WrapMode::Repeat),
        [0.1, 0.1, 0.1, 1.0],
        tris,
    )
}

/// A plane at `angle_deg` (0 < angle <= 90) to the view direction, filling
/// the whole screen: the centre ray meets it at distance 1 and the plane's
/// horizon lies above the top edge (the vertical field of view is
/// `min(60, 1.8 * angle)` degrees, so small angles mean a long lens). The
/// plane is one quad, 2 triangles, whose corners project 2% outside the
/// screen. The texture repeats `uv_repeat` times across the screen's width
/// where the centre ray meets the plane (square texels there); v grows
/// towards the viewer. Anisotropy at the centre is 1 / sin(angle) and
/// grows towards the top edge. Name `grazing_plane`, clear black.
pub fn grazing_plane(
    width: u32,
    height: u32,
    angle_deg: f64,
    uv_repeat: f64,
    wrap: Wrap,
) -> Result<Scene> {
    check_finite("grazing angle", angle_deg)?;
    if angle_deg <= 0.0 || angle_deg > 90.0 {
        return Err(Error::InvalidScene(format!(
            "grazing angle {angle_deg} is outside (0, 90] degrees"
        )));
    }
    let aspect = f64::from(width) / f64::from(height);
    let fovy = (1.8 * angle_deg).min(60.0);
    let t = (fovy.to_radians() / 2.0).tan();
    let (s, c) = angle_deg.to_radians().sin_cos();
    // Plane through p0 = (0, 0, -1) spanned by x and the receding direction
    // `along` = (0, s, -c), which makes `angle` with the view direction -z.
    let (normal, along, p0) = (
        DVec3::new(0.0, c, s),
        DVec3::new(0.0, s, -c),
        DVec3::new(0.0, 0.0, -1.0),
    );
    let mvp = perspective(fovy, aspect, 0.05, 1000.0);
    let uv_scale = uv_repeat / (2.0 * t * aspect);
    // The ray through NDC (sx, sy) * 1.02 hits the plane at lambda * ray;
    // n.ray < 0 for every corner because the horizon is above the top edge.
    let corner = |sx: f64, sy: f64| {
        let ray = DVec3::new(1.02 * sx * t * aspect, 1.02 * sy * t, -1.0);
        let hit = ray * (normal.dot(p0) / normal.dot(ray));
        let (a, b) = (hit.x, (hit - p0).dot(along));
        project(&mvp, hit, [a * uv_scale, -b * uv_scale])
    };
    let tris = quad(
        corner(-1.0, 1.0),
        corner(1.0, 1.0),
        corner(1.0, -1.0),
        corner(-1.0, -1.0),
    );
    Scene::new(
        "grazing_plane",
        width,
        height,
        wrap,
        [0.0, 0.0, 0.0, 1.0],
        tris.to_vec(),
    )
}

/// A floor and a side wall that pass beside and behind the eye, so their
/// triangles cross the near plane and have vertices with w <= 0: only the
/// part in front of the near plane may render (docs/scene-format.md clipping). Camera
/// pitched 20 degrees down, 60 degree lens (near 0.1, far 200); the floor
/// y = -1 and the wall x = 1.5 run from z = +6 (behind) to z = -80; texture
/// coordinates are world units / 2. Wrap repeat, clear dark blue. Name
/// `near_plane_crossing`.
pub fn near_plane_crossing(width: u32, height: u32) -> Result<Scene> {
    let mvp = perspective(60.0, f64::from(width) / f64::from(height), 0.1, 200.0)
        * DMat4::from_rotation_x(20f64.to_radians());
    let p = |x: f64, y: f64, z: f64, u: f64, v: f64| {
        project(&mvp, DVec3::new(x, y, z), [u / 2.0, v / 2.0])
    };
    let (z_back, z_front) = (6.0, -80.0);
    let mut tris = Vec::new();
    // Floor: u = x, v = -z.
    tris.extend(quad(
        p(-30.0, -1.0, z_front, -30.0, -z_front),
        p(30.0, -1.0, z_front, 30.0, -z_front),
        p(30.0, -1.0, z_back, 30.0, -z_back),
        p(-30.0, -1.0, z_back, -30.0, -z_back),
    ));
    // Wall at x = 1.5 from the floor up to y = 4: u = -z, v = -y.
    tris.extend(quad(
        p(1.5, 4.0, z_back, -z_back, -4.0),
        p(1.5, 4.0, z_front, -z_front, -4.0),
        p(1.5, -1.0, z_front, -z_front, 1.0),
        p(1.5, -1.0, z_back, -z_back, 1.0),
    ));
    Scene::new(
        "near_plane_crossing",
        width,
        height,
        Wrap::both(WrapMode::Repeat),
        [0.05, 0.05, 0.2, 1.0],
        tris,
    )
}

/// A tunnel seen from inside: a cylinder of radius 1 around the z axis from
/// z = -0.3 to z = -`length`, cut into `segments` around and `rings` along
/// (2 * segments * rings triangles; 96 x 30 gives the peers' 5760), viewed
/// from (0.25, -0.15, 0) turned 5 degrees, 70 degree lens (near 0.05, far
/// `length` + 10). The texture wraps 4 times around (u) with square texels
/// along the axis (v); the far opening shows the clear colour. Every
/// vertex is in front of the near plane. Ring vertices are computed once,
/// so neighbouring triangles share exact positions. Wrap repeat, name
/// `tunnel`.
pub fn tunnel(width: u32, height: u32, segments: u32, rings: u32, length: f64) -> Result<Scene> {
    if segments < 3 || rings < 1 || !length.is_finite() || length <= 0.3 {
        return Err(Error::InvalidScene(format!(
            "tunnel needs segments >= 3, rings >= 1, length > 0.3 (got {segments}, {rings}, {length})"
        )));
    }
    let view = DMat4::from_rotation_y(5f64.to_radians())
        * DMat4::from_translation(DVec3::new(-0.25, 0.15, 0.0));
    let mvp = perspective(
        70.0,
        f64::from(width) / f64::from(height),
        0.05,
        length + 10.0,
    ) * view;
    let around = 4.0;
    let z = |i: u32| -0.3 - (length - 0.3) * f64::from(i) / f64::from(rings);
    let ring: Vec<Vec<Vertex>> = (0..=rings)
        .map(|i| {
            (0..=segments)
                .map(|j| {
                    let phi = TAU * f64::from(j % segments) / f64::from(segments);
                    let u = around * f64::from(j) / f64::from(segments);
                    let v = -z(i) * around / TAU;
                    project(&mvp, DVec3::new(phi.cos(), phi.sin(), z(i)), [u, v])
                })
                .collect()
        })
        .collect();
    let tris = grid_quads(&ring);
    Scene::new(
        "tunnel",
        width,
        height,
        Wrap::both(WrapMode::Repeat),
        [0.0, 0.0, 0.0, 1.0],
        tris,
    )
}

/// `count` triangles around a shared vertex at pixel `centre` (y down),
/// reaching `radius` pixels out, in screen space (w = 1, ndc z 0.5). The
/// rim points start at an odd angle so no edge is axis-aligned, the last
/// triangle reuses the first rim point exactly, and every other triangle
/// is wound the other way (both windings are drawn). uv = pixel / size, so
/// the texture maps onto the screen; wrap clamp. Every sample inside the
/// rim polygon must be covered exactly once (watertightness). Name `fan`.
pub fn fan(width: u32, height: u32, centre: [f64; 2], radius: f64, count: u32) -> Result<Scene> {
    if count < 3 {
        return Err(Error::InvalidScene(format!(
            "a fan needs at least 3 triangles, got {count}"
        )));
    }
    let (w, h) = (f64::from(width), f64::from(height));
    let at = |px: f64, py: f64| pixel_vertex(px, py, width, height, 0.5, [px / w, py / h]);
    let rim: Vec<Vertex> = (0..count)
        .map(|k| {
            let a = 0.1234 + TAU * f64::from(k) / f64::from(count);
            at(centre[0] + radius * a.cos(), centre[1] + radius * a.sin())
        })
        .collect();
    let hub = at(centre[0], centre[1]);
    let tris = (0..rim.len())
        .map(|k| {
            let (a, b) = (rim[k], rim[(k + 1) % rim.len()]);
            if k % 2 == 0 { [hub, a, b] } else { [hub, b, a] }
        })
        .collect();
    Scene::new(
        "fan",
        width,
        height,
        Wrap::both(WrapMode::Clamp),
        [0.0, 0.0, 0.0, 1.0],
        tris,
    )
}

/// An edge scene for anti-aliasing: on a grey clear colour, a tilted
/// square (silhouettes at every angle, near-horizontal ones included), a
/// fan of slivers thinner than a pixel at their tips, and two large
/// triangles crossing in depth (their intersection line an edge no
/// triangle has). Texture coordinates are screen position / size (the
/// second crossing triangle's moved by 1/8 in u), so a texture shows once
/// across the image; wrap clamp.
pub fn edge_scene(width: u32, height: u32) -> Result<Scene> {
    let (w, h) = (f64::from(width), f64::from(height));
    let at = |x: f64, y: f64, z: f64| {
        let (px, py) = (x * w, y * h);
        pixel_vertex(px, py, width, height, z, [x, y])
    };
    let mut tris = Vec::new();
    // A square turned 7 degrees (edges near horizontal and vertical).
    let (cx, cy, r, a) = (0.3, 0.3, 0.2, 7f64.to_radians());
    let corner = |k: f64| {
        let t = a + k * TAU / 4.0;
        at(cx + r * t.cos() * h / w, cy + r * t.sin(), 0.2)
    };
    tris.extend(quad(corner(0.0), corner(1.0), corner(2.0), corner(3.0)));
    // Slivers from a hub, each a few degrees wide.
    let hub = (0.75, 0.25);
    for k in 0..12 {
        let t0 = 0.2 + f64::from(k) * 0.45;
        let t1 = t0 + 0.035;
        let p = |t: f64| at(hub.0 + 0.22 * t.cos() * h / w, hub.1 + 0.22 * t.sin(), 0.4);
        tris.push([at(hub.0, hub.1, 0.4), p(t0), p(t1)]);
    }
    // Two triangles crossing in depth along a slanted line.
    tris.push([at(0.05, 0.55, -0.5), at(0.95, 0.6, 0.9), at(0.4, 0.97, -0.5)]);
    // The second shows the texture moved by an eighth, so where it is in
    // front is visible (a checker of 8 cells shows its inverse).
    let moved = |x: f64, y: f64, z: f64| Vertex { uv: [x + 0.125, y], ..at(x, y, z) };
    tris.push([moved(0.1, 0.95, 0.9), moved(0.9, 0.55, -0.4), moved(0.7, 0.98, -0.4)]);
    Scene::new("edges", width, height, Wrap::both(WrapMode::Clamp), [0.5, 0.5, 0.5, 1.0], tris)
}

// ---- bump-mapped scenes (docs/scene-format.md, "Bump mapping") ----

/// A small integer hash in [0, 1) (deterministic texture noise).
fn hash01(x: u32, y: u32, seed: u32) -> f64 {
    let mut h = x.wrapping_mul(0x9E37_79B1) ^ y.wrapping_mul(0x85EB_CA77) ^ seed.wrapping_mul(0xC2B2_AE3D);
    h ^= h >> 15;
    h = h.wrapping_mul(0x2C1B_3C6D);
    h ^= h >> 12;
    h = h.wrapping_mul(0x297A_2D39);
    h ^= h >> 15;
    f64::from(h) / 4_294_967_296.0
}

/// Brick layout of a `size`-texel tile (bricks 32 x 16 texels scaled to
/// the tile, every other row offset by half a brick): the distance in
/// texels from `(x, y)` to the nearest mortar line and the brick's index.
fn brick_at(x: u32, y: u32, size: u32) -> (f64, (u32, u32)) {
    let (bw, bh) = ((size / 4).max(2), (size / 8).max(2));
    let row = y / bh;
    let xo = (x + if row % 2 == 1 { bw / 2 } else { 0 }) % size;
    let (cx, cy) = (xo % bw, y % bh);
    let dx = f64::from(cx.min(bw - 1 - cx));
    let dy = f64::from(cy.min(bh - 1 - cy));
    (dx.min(dy), (xo / bw, row))
}

/// The 8-bit heights of a square brick tile of `size` texels (tiles
/// seamlessly): mortar at 0.1, bricks rising over a 3-texel bevel to
/// about 0.8 with a little per-texel roughness.
pub fn brick_heights(size: u32) -> Vec<u8> {
    (0..size)
        .flat_map(|y| (0..size).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (d, (i, j)) = brick_at(x, y, size);
            let h = if d < 1.0 {
                0.1
            } else {
                let bevel = ((d - 0.5) / 3.0).min(1.0);
                0.1 + 0.65 * bevel + 0.06 * hash01(i, j, 7) + 0.04 * hash01(x, y, 3)
            };
            (h.clamp(0.0, 1.0) * 255.0).round() as u8
        })
        .collect()
}

/// The base colour of the brick tile of [`brick_heights`]: brick reds
/// varying per brick, grey mortar (RGBA8, opaque).
pub fn brick_texture(size: u32) -> Result<Texture> {
    Texture::from_fn(size, size, ColorEncoding::Linear, |x, y| {
        let (d, (i, j)) = brick_at(x, y, size);
        if d < 1.0 {
            [150, 146, 140, 255]
        } else {
            let k = 0.8 + 0.35 * hash01(i, j, 11) + 0.1 * hash01(x, y, 5);
            let c = |v: f64| (v * k).round().clamp(0.0, 255.0) as u8;
            [c(170.0), c(78.0), c(52.0), 255]
        }
    })
}

/// An 8-bit height map of [`brick_heights`], mips not built.
pub fn brick_height_map(size: u32) -> Result<crate::bump::HeightMap> {
    crate::bump::HeightMap::from_unorm8(size, size, &brick_heights(size))
}

/// A signed value in [-1, 1] as an 8-bit du/dv texel: `q = round(d * 127
/// + 128)` (docs/scene-format.md reads `q` back as `(q - 128) / 127`).
pub fn dudv_q8(d: f64) -> u8 {
    (d.clamp(-1.0, 1.0) * 127.0 + 128.0).round() as u8
}

/// The 8-bit du/dv texels (du, dv, L) of a square tile of water ripples
/// of `size` texels: sums of sines with whole periods across the tile (so
/// it tiles), du and dv in about [-0.9, 0.9], L in [0.3, 1].
pub fn wave_dudv(size: u32) -> Vec<[u8; 3]> {
    let n = f64::from(size);
    (0..size)
        .flat_map(|y| (0..size).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (fx, fy) = (f64::from(x) / n, f64::from(y) / n);
            let du = 0.55 * (TAU * (2.0 * fx + fy)).sin() + 0.35 * (TAU * (5.0 * fx - 3.0 * fy)).cos();
            let dv = 0.5 * (TAU * (fx - 3.0 * fy)).cos() + 0.4 * (TAU * (4.0 * fx + 2.0 * fy)).sin();
            let l = 0.65 + 0.35 * (TAU * (3.0 * fx + 2.0 * fy)).sin();
            [dudv_q8(du), dudv_q8(dv), (l * 255.0).round() as u8]
        })
        .collect()
}

/// A du/dv map of [`wave_dudv`] (luminance kept), mips not built.
pub fn wave_dudv_map(size: u32) -> Result<crate::bump::DudvMap> {
    let t: Vec<[u16; 3]> = wave_dudv(size).iter().map(|q| q.map(u16::from)).collect();
    crate::bump::DudvMap::from_channels(size, size, 8, &t, true)
}

/// Deep water: a dark blue-green with faint per-texel variation (RGBA8).
pub fn water_texture(size: u32) -> Result<Texture> {
    Texture::from_fn(size, size, ColorEncoding::Linear, |x, y| {
        let k = 0.85 + 0.3 * hash01(x, y, 13);
        let c = |v: f64| (v * k).round() as u8;
        [c(20.0), c(60.0), c(80.0), 255]
    })
}

/// A sky environment map (`width` x `height`, RGBA8): blue from the
/// zenith (row 0) to a pale horizon, white clouds whose edges are sharp
/// enough to show the ripples, a sun disk.
pub fn sky_texture(width: u32, height: u32) -> Result<Texture> {
    let (w, h) = (f64::from(width), f64::from(height));
    Texture::from_fn(width, height, ColorEncoding::Linear, |x, y| {
        let (fx, fy) = (f64::from(x) / w, f64::from(y) / h);
        let sky = [40.0 + 150.0 * fy, 90.0 + 130.0 * fy, 200.0 + 50.0 * fy];
        let c = 0.5 * (TAU * (3.0 * fx + 0.3 * (TAU * 2.0 * fy).sin())).sin()
            + 0.35 * (TAU * (7.0 * fx + 2.0 * fy)).sin()
            + 0.25 * (TAU * 4.0 * fy).cos();
        let cloud = ((c - 0.2) * 3.0).clamp(0.0, 1.0);
        let (dx, dy) = ((fx - 0.7) * w, (fy - 0.35) * h);
        let sun = if dx * dx + dy * dy < 25.0 { 1.0 } else { 0.0 };
        let mix = |k: usize| {
            let v = sky[k] * (1.0 - cloud) + 245.0 * cloud;
            (v * (1.0 - sun) + 255.0 * sun).round().clamp(0.0, 255.0) as u8
        };
        [mix(0), mix(1), mix(2), 255]
    })
}

/// The emboss scene's parameters: scale 4, light from the upper left
/// (0.4, -0.3, 0.87), ambient 0.15.
pub fn bump_emboss_params() -> Result<crate::bump::Emboss> {
    crate::bump::Emboss::new(4.0, [0.4, -0.3, 0.87], 0.15)
}

/// The EMBM scene's parameters: matrix 0.08 I, reflect 0.6, luminance
/// [1, 0] (the reflection times L).
pub fn bump_embm_params() -> Result<crate::bump::Embm> {
    crate::bump::Embm::new([[0.08, 0.0], [0.0, 0.08]], 0.6, Some([1.0, 0.0]))
}

/// The emboss scene: the peers' floor ([`floor_plane`], yaw 25, 0.5 uv per
/// unit) at `width` x `height`, for the 128-texel brick tile
/// ([`brick_texture`], [`brick_heights`]) with [`bump_emboss_params`]:
/// magnified bricks in front, minified to the horizon, where level-0
/// gradients alias. Name `bump_emboss`.
pub fn bump_emboss_scene(width: u32, height: u32) -> Result<Scene> {
    renamed(&floor_plane(width, height, 25.0, 0.5)?, "bump_emboss")
}

/// The EMBM scene: a plane at 20 degrees ([`grazing_plane`], texture 3
/// times across, repeat) at `width` x `height`, water ([`water_texture`],
/// 64 texels, [`wave_dudv`]) reflecting a 128 x 64 sky ([`sky_texture`])
/// with [`bump_embm_params`]; environment coordinates `(s, t) = (0.5 u +
/// 0.1, 0.25 v + 0.2)`. Name `bump_embm`.
pub fn bump_embm_scene(width: u32, height: u32) -> Result<Scene> {
    let s = renamed(&grazing_plane(width, height, 20.0, 3.0, Wrap::both(WrapMode::Repeat))?, "bump_embm")?;
    let st = s.triangles().iter().map(|t| t.map(|v| [0.5 * v.uv[0] + 0.1, 0.25 * v.uv[1] + 0.2])).collect();
    s.with_env_coords(st)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    /// Screen position in pixels of a clip-space vertex (docs/scene-format.md mapping).
    fn screen(v: &Vertex, w: u32, h: u32) -> (f64, f64) {
        let [x, y, _, cw] = v.clip;
        (
            (x / cw + 1.0) / 2.0 * f64::from(w),
            (1.0 - y / cw) / 2.0 * f64::from(h),
        )
    }

    /// True when pixel position `p` lies inside the projection of some
    /// triangle (all vertices must have w > 0).
    fn covered(s: &Scene, p: (f64, f64)) -> bool {
        s.triangles().iter().any(|t| {
            let q = t.map(|v| screen(&v, s.width(), s.height()));
            let edge = |a: (f64, f64), b: (f64, f64)| {
                (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0)
            };
            let e = [edge(q[0], q[1]), edge(q[1], q[2]), edge(q[2], q[0])];
            e.iter().all(|&x| x >= 0.0) || e.iter().all(|&x| x <= 0.0)
        })
    }

    #[test]
    fn grazing_plane_and_tunnel_walls_fill_the_screen() {
        let plane = grazing_plane(64, 48, 10.0, 8.0, Wrap::both(WrapMode::Repeat)).unwrap();
        for j in 0..48 {
            for i in 0..64 {
                assert!(
                    covered(&plane, (i as f64 + 0.5, j as f64 + 0.5)),
                    "plane pixel {i}, {j}"
                );
            }
        }
        // The tunnel's walls reach every screen border; only its far opening is empty.
        let t = tunnel(64, 48, 96, 30, 40.0).unwrap();
        for k in 0..64 {
            let x = k as f64 + 0.5;
            assert!(
                covered(&t, (x, 0.5)) && covered(&t, (x, 47.5)),
                "tunnel column {k}"
            );
        }
        for k in 0..48 {
            let y = k as f64 + 0.5;
            assert!(
                covered(&t, (0.5, y)) && covered(&t, (63.5, y)),
                "tunnel row {k}"
            );
        }
    }

    #[test]
    fn perspective_matches_glam_gl_convention() {
        let m = perspective(70.0, 4.0 / 3.0, 0.1, 1000.0);
        // make_examples.py's entries (row, column).
        let f = 1.0 / 35f64.to_radians().tan();
        let rows = [
            [f * 0.75, 0.0, 0.0, 0.0],
            [0.0, f, 0.0, 0.0],
            [0.0, 0.0, 1000.1 / -999.9, 200.0 / -999.9],
            [0.0, 0.0, -1.0, 0.0],
        ];
        for (r, row) in rows.iter().enumerate() {
            for (c, &x) in row.iter().enumerate() {
                assert!(
                    (m.col(c)[r] - x).abs() < 1e-12,
                    "m[{r}][{c}] = {} vs {x}",
                    m.col(c)[r]
                );
            }
        }
        // A point on the near plane maps to ndc z = -1, on the far plane to +1.
        let n = m * DVec4::new(0.0, 0.0, -0.1, 1.0);
        let f = m * DVec4::new(0.0, 0.0, -1000.0, 1.0);
        assert!((n.z / n.w + 1.0).abs() < 1e-12 && (f.z / f.w - 1.0).abs() < 1e-9);
    }

    #[test]
    fn checker_alternates_cells_starting_white() {
        let t = checker(8, 4, 4).unwrap();
        let b = rgba8_bytes(&t);
        let px = |x: usize, y: usize| b[(y * 8 + x) * 4];
        assert_eq!(
            [px(0, 0), px(1, 0), px(2, 0), px(0, 1), px(2, 1)],
            [255, 255, 0, 0, 255]
        );
        assert!(checker(0, 4, 4).is_err());
    }

    #[test]
    fn grid_texture_has_lines_every_ten_texels_and_ramps() {
        let t = grid_texture(300, 200).unwrap();
        let b = rgba8_bytes(&t);
        let px = |x: usize, y: usize| &b[(y * 300 + x) * 4..(y * 300 + x) * 4 + 4];
        assert_eq!(px(10, 5), WHITE);
        assert_eq!(px(5, 20), WHITE);
        assert_eq!(px(299, 199), [255, 255, 230, 255]);
        assert_eq!(px(1, 1), [0, 1, 30, 255]);
    }

    #[test]
    fn ramp16_spans_the_full_range() {
        let d = ramp16_data(5, 3);
        assert_eq!(d.len(), 60);
        assert_eq!(&d[..4], &[0, 0, 0, 65535]);
        assert_eq!(&d[56..], &[65535, 65535, 65535, 65535]);
        assert!(ramp16_texture(5, 3).is_ok());
    }

    #[test]
    fn textured_quad_at_one_texel_per_pixel_is_the_texel_grid_layout() {
        let size = TextureSize::new(256, 192).unwrap();
        let s =
            textured_quad(256, 192, 1.0, size, Wrap::both(WrapMode::Clamp), [0.0, 0.0]).unwrap();
        let t = s.triangles();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0][0], Vertex::from_array([-1.0, 1.0, 0.5, 1.0, 0.0, 0.0]));
        assert_eq!(t[0][2], Vertex::from_array([1.0, -1.0, 0.5, 1.0, 1.0, 1.0]));
        assert_eq!(
            t[1][2],
            Vertex::from_array([-1.0, -1.0, 0.5, 1.0, 0.0, 1.0])
        );
        let s =
            textured_quad(100, 50, 2.0, size, Wrap::both(WrapMode::Repeat), [3.0, 0.0]).unwrap();
        assert_eq!(s.triangles()[0][1].uv, [3.0 + 200.0 / 256.0, 0.0]);
    }

    #[test]
    fn grazing_plane_corners_project_just_outside_the_screen() {
        for angle in [1.0, 10.0, 45.0, 90.0] {
            let s = grazing_plane(1024, 768, angle, 8.0, Wrap::both(WrapMode::Repeat)).unwrap();
            for v in s.triangles().iter().flatten() {
                let [x, y, z, w] = v.clip;
                assert!(w > 0.05 && z.abs() < w, "angle {angle}: {v:?}");
                assert!((x.abs() / w - 1.02).abs() < 1e-9 && (y.abs() / w - 1.02).abs() < 1e-9);
            }
        }
        for bad in [0.0, 91.0, f64::NAN] {
            assert!(
                grazing_plane(8, 8, bad, 1.0, Wrap::both(WrapMode::Repeat)).is_err(),
                "{bad}"
            );
        }
    }

    #[test]
    fn grazing_plane_has_square_texels_at_the_centre_at_ninety_degrees() {
        // Facing the camera: u and v grow at the same rate across the screen.
        let s = grazing_plane(800, 800, 90.0, 4.0, Wrap::both(WrapMode::Repeat)).unwrap();
        let t = &s.triangles()[0];
        let du = t[1].uv[0] - t[0].uv[0];
        let dv = t[2].uv[1] - t[1].uv[1];
        assert!(
            (du - 4.0 * 1.02).abs() < 1e-9 && (dv - du).abs() < 1e-9,
            "{du} {dv}"
        );
    }

    #[test]
    fn near_plane_crossing_has_vertices_behind_the_eye() {
        let s = near_plane_crossing(640, 480).unwrap();
        let ws: Vec<f64> = s.triangles().iter().flatten().map(|v| v.clip[3]).collect();
        assert!(ws.iter().any(|&w| w < 0.0) && ws.iter().any(|&w| w > 0.1));
    }

    #[test]
    fn tunnel_has_the_peers_triangle_count_and_no_vertex_behind_the_near_plane() {
        let s = tunnel(1024, 768, 96, 30, 40.0).unwrap();
        assert_eq!(s.triangles().len(), 5760);
        for v in s.triangles().iter().flatten() {
            assert!(v.clip[2] > -v.clip[3] && v.clip[2] < v.clip[3], "{v:?}");
        }
        // The seam reuses the first column's position exactly.
        let t = s.triangles();
        assert_eq!(t[2 * 95][1].clip, t[0][0].clip);
    }

    #[test]
    fn fan_triangles_share_the_hub_and_close_exactly() {
        let s = fan(64, 64, [31.3, 32.7], 20.0, 7).unwrap();
        let t = s.triangles();
        assert_eq!(t.len(), 7);
        assert!(t.iter().all(|tri| tri[0] == t[0][0]));
        // Triangle 6 (even) ends on rim point 0, which starts triangle 0.
        assert_eq!(t[6][2], t[0][1]);
        let (x, y) = screen(&t[0][0], 64, 64);
        assert!((x - 31.3).abs() < 1e-9 && (y - 32.7).abs() < 1e-9);
    }

    #[test]
    fn rounding_keeps_shared_vertices_shared_and_shortens_numbers() {
        let s = round_significant(&tunnel(64, 48, 8, 2, 5.0).unwrap(), 7).unwrap();
        let t = s.triangles();
        assert_eq!(t[0][2], t[1][1]);
        for v in t.iter().flatten() {
            for x in v.clip.iter().chain(&v.uv) {
                let digits = format!("{x:e}")
                    .chars()
                    .filter(|c| c.is_ascii_digit())
                    .count();
                assert!(digits <= 7 + 3, "{x}");
            }
        }
    }

    #[test]
    fn shift_uv_moves_every_coordinate_by_whole_periods() {
        let size = TextureSize::new(4, 4).unwrap();
        let s = textured_quad(4, 4, 1.0, size, Wrap::both(WrapMode::Repeat), [0.0, 0.0]).unwrap();
        let shifted = shift_uv(&s, [1e7, -3.0]).unwrap();
        assert_eq!(shifted.triangles()[0][2].uv, [1e7 + 1.0, -2.0]);
        assert_eq!(renamed(&shifted, "x").unwrap().name(), "x");
    }

    #[test]
    fn renaming_shifting_and_rounding_keep_environment_coordinates() {
        let s = bump_embm_scene(32, 24).unwrap();
        let env = s.env_coords().unwrap().to_vec();
        assert_eq!(renamed(&s, "x").unwrap().env_coords(), Some(&env[..]));
        assert_eq!(shift_uv(&s, [1.0, 2.0]).unwrap().env_coords(), Some(&env[..]));
        let r = round_significant(&s, 3).unwrap();
        let (a, b) = (r.env_coords().unwrap()[0][1], env[0][1]);
        assert!((a[0] - b[0]).abs() <= 1e-2 * b[0].abs() && (a[1] - b[1]).abs() <= 1e-2 * b[1].abs(), "{a:?} {b:?}");
        assert_eq!(bump_emboss_scene(32, 24).unwrap().env_coords(), None);
    }

    #[test]
    fn bump_fixtures_tile_and_follow_the_pinned_dudv_encoding() {
        assert_eq!((dudv_q8(-1.0), dudv_q8(0.0), dudv_q8(1.0), dudv_q8(0.5)), (1, 128, 255, 192));
        let h = brick_heights(128);
        assert_eq!(h.len(), 128 * 128);
        assert!(h.iter().any(|&x| x < 30) && h.iter().any(|&x| x > 190));
        let d = wave_dudv(64);
        // Whole periods: column 63 is next to column 0 (a small step).
        for y in 0..64 {
            let (a, b) = (d[y * 64][0] as i32, d[y * 64 + 63][0] as i32);
            assert!((a - b).abs() < 40, "row {y}: {a} {b}");
        }
        assert!(d.iter().all(|q| q[0] >= 1 && q[1] >= 1));
        brick_height_map(128).unwrap();
        wave_dudv_map(64).unwrap();
        brick_texture(128).unwrap();
        water_texture(64).unwrap();
        sky_texture(128, 64).unwrap();
        bump_emboss_params().unwrap();
        bump_embm_params().unwrap();
    }
}
