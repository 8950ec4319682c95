//! The lecture's texturing artifacts, each SIDE BY SIDE with its fix: one
//! wider PNG per artifact (panels left to right, 4-pixel white separator).
//!
//! ```text
//! cargo run --release --example gallery -- OUT_DIR
//! ```
//!
//! Prints one line per file: its name, the panels left to right, and what
//! to look for.

use std::path::Path;
use std::process::ExitCode;
use texrast::gallery::{magnified_quad, perspective_quad, side_by_side, tiled_floor, tilted_square};
use texrast::scenes::{checker, edge_scene, grazing_plane, grid_texture};
use texrast::{
    AaMode, BumpTextures, ColorEncoding, DudvMap, Embm, Emboss, FilterMode, HeightMap, Image, Interpolation,
    LodGranularity, LodModel, Material, RenderOptions, Renderer, Scene, Texture, Wrap, WrapMode,
};

/// Width of each panel.
const WIDTH: u32 = 480;
/// Height of each panel.
const HEIGHT: u32 = 360;
/// Pixels between panels.
const GAP: u32 = 4;

/// One output file: a scene and texture rendered with several options.
struct Artifact {
    file: &'static str,
    what: &'static str,
    scene: Scene,
    texture: Texture,
    panels: Vec<(&'static str, RenderOptions)>,
    /// Each panel rendered at 1/zoom of the panel size and enlarged by
    /// pixel replication, so single pixels (staircases, samples) show.
    zoom: u32,
    /// Bump maps per panel (empty, or `None` for a panel: plain texturing).
    bumps: Vec<Option<BumpTextures>>,
}

/// `opts(mode)` with anti-aliasing `aa`.
fn aa(mode: FilterMode, aa: &str) -> RenderOptions {
    RenderOptions { aa: aa.parse::<AaMode>().expect("aa name"), ..opts(mode) }
}

/// `img` enlarged `k` times by pixel replication.
fn enlarged(img: &Image, k: u32) -> Image {
    if k == 1 {
        return img.clone();
    }
    let mut out = Image::zeroed(img.width() * k, img.height() * k);
    let w = out.width() as usize;
    let bytes = out.as_bytes_mut();
    for y in 0..img.height() * k {
        for x in 0..img.width() * k {
            let i = (y as usize * w + x as usize) * 4;
            bytes[i..i + 4].copy_from_slice(&img.pixel(x / k, y / k));
        }
    }
    out
}

#[path = "common/out_dir.rs"]
mod out_dir;

fn main() -> ExitCode {
    out_dir::main_with_out_dir("gallery", run)
}

fn opts(mode: FilterMode) -> RenderOptions {
    RenderOptions::with_mode(mode)
}

fn with_mips(mut t: Texture) -> Texture {
    t.build_mips();
    t
}

fn artifacts() -> texrast::Result<Vec<Artifact>> {
    let repeat = Wrap::both(WrapMode::Repeat);
    let fine_checker = with_mips(checker(256, 256, 32)?);
    let grid = with_mips(grid_texture(256, 256)?);
    let mut v = vec![
        Artifact {
            file: "pixelization.png",
            what: "a 64x64 grid texture magnified 10x, turned 20 degrees: point shows square texel blocks and \
                   staircase edges, bilinear is smooth but blurry",
            scene: magnified_quad(WIDTH, HEIGHT, 0.1, 64, 20.0)?,
            texture: with_mips(grid_texture(64, 64)?),
            panels: vec![("point", opts(FilterMode::Point)), ("bilinear", opts(FilterMode::Bilinear))],
            zoom: 1,
            bumps: vec![],
        },
        Artifact {
            file: "perspective.png",
            what: "one floor quad (2 triangles) in strong perspective: affine uv bends the checker lines and \
                   breaks them along the diagonal, perspective-correct keeps them straight",
            scene: perspective_quad(WIDTH, HEIGHT, 1.0)?,
            texture: with_mips(checker(256, 256, 8)?),
            panels: vec![
                ("affine", RenderOptions { interp: Interpolation::Affine, ..opts(FilterMode::Trilinear) }),
                ("perspective", opts(FilterMode::Trilinear)),
            ],
            zoom: 1,
            bumps: vec![],
        },
        Artifact {
            file: "moire.png",
            what: "a fine checker floor to the horizon: bilinear without mips aliases into moire in the \
                   distance, trilinear averages it to grey, aniso16 keeps detail further out without moire",
            scene: tiled_floor(WIDTH, HEIGHT, 1, 4, 25.0, 0.25)?,
            texture: fine_checker.clone(),
            panels: vec![
                ("bilinear", opts(FilterMode::Bilinear)),
                ("trilinear", opts(FilterMode::Trilinear)),
                ("aniso16", opts("aniso16".parse()?)),
            ],
            zoom: 1,
            bumps: vec![],
        },
        Artifact {
            file: "mip_banding.png",
            what: "a floor with a 256x256 grid texture: mip_bilinear switches level abruptly, so the grid \
                   lines go from crisp to blurred at visible seams (bands); trilinear blends levels smoothly",
            scene: tiled_floor(WIDTH, HEIGHT, 1, 4, 0.0, 1.0)?,
            texture: grid.clone(),
            panels: vec![
                ("mip_bilinear", opts(FilterMode::MipBilinear)),
                ("trilinear", opts(FilterMode::Trilinear)),
            ],
            zoom: 1,
            bumps: vec![],
        },
        Artifact {
            file: "lod_cracking.png",
            what: "a floor of 1600 long thin triangles (100 x 8 cells), trilinear: one LOD per triangle \
                   gives neighbours different levels, sharp and blurred patches meet at seams along \
                   triangle edges; per-pixel LOD is seamless",
            scene: tiled_floor(WIDTH, HEIGHT, 100, 8, 10.0, 0.5)?,
            texture: grid,
            panels: vec![
                (
                    "triangle",
                    RenderOptions { granularity: LodGranularity::Triangle, ..opts(FilterMode::Trilinear) },
                ),
                ("pixel", opts(FilterMode::Trilinear)),
            ],
            zoom: 1,
            bumps: vec![],
        },
        Artifact {
            file: "lod_models.png",
            what: "an oblique plane (15 degrees), trilinear, LOD from BLUR | SHARP | LOCKHEED | EXACT: \
                   sharp (shortest column) aliases; blur, lockheed and exact look alike, exact \
                   (the largest singular value, never below the other two) the blurriest",
            scene: grazing_plane(WIDTH, HEIGHT, 15.0, 1.5, repeat)?,
            texture: fine_checker,
            panels: LodModel::all()
                .into_iter()
                .map(|m| {
                    let name = match m {
                        LodModel::Blur => "blur",
                        LodModel::Sharp => "sharp",
                        LodModel::Lockheed => "lockheed",
                        LodModel::Exact => "exact",
                    };
                    (name, RenderOptions { lod_model: m, ..opts(FilterMode::Trilinear) })
                })
                .collect(),
            zoom: 1,
            bumps: vec![],
        },
        Artifact {
            file: "edge_aa.png",
            what: "silhouettes, slivers and two triangles crossing in depth, 4x enlarged: no anti-aliasing \
                   shows staircases and broken slivers, msaa4 four steps of coverage, edge the exact area \
                   (the crossing line smooth too)",
            scene: edge_scene(WIDTH / 4, HEIGHT / 4)?,
            texture: with_mips(checker(64, 64, 8)?),
            panels: vec![
                ("none", opts(FilterMode::Trilinear)),
                ("msaa4", aa(FilterMode::Trilinear, "msaa4")),
                ("edge", aa(FilterMode::Trilinear, "edge")),
            ],
            zoom: 4,
            bumps: vec![],
        },
        Artifact {
            file: "grids_aa.png",
            what: "a square turned 3 degrees, 4x enlarged: the ordered 2x2 grid has only 3 grey levels \
                   along near-horizontal edges (its samples share rows), the rotated grid (rgss4) 5",
            scene: tilted_square(WIDTH / 4, HEIGHT / 4)?,
            texture: with_mips(Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [255; 4])?),
            panels: vec![
                ("ssaa2x2", aa(FilterMode::Bilinear, "ssaa2x2")),
                ("rgss4", aa(FilterMode::Bilinear, "rgss4")),
            ],
            zoom: 4,
            bumps: vec![],
        },
        Artifact {
            file: "mask16.png",
            what: "two triangles crossing in depth, 2x enlarged: msaa16 keeps depth per sample and shows \
                   the crossing; mask16 (the lecture's coverage mask, front to back by nearest depth, no \
                   depth per sample) lets the triangle sorted first overwrite where it is behind",
            scene: edge_scene(WIDTH / 2, HEIGHT / 2)?,
            texture: with_mips(checker(64, 64, 8)?),
            panels: vec![
                ("msaa16", aa(FilterMode::Trilinear, "msaa16")),
                ("mask16", aa(FilterMode::Trilinear, "mask16")),
            ],
            zoom: 2,
            bumps: vec![],
        },
        Artifact {
            file: "accumulation.png",
            what: "the accumulation buffer with 1, 4, 16 and 64 jittered passes, 2x enlarged: edges \
                   smooth out as passes add, each pass a whole frame (times on the line)",
            scene: edge_scene(WIDTH / 2, HEIGHT / 2)?,
            texture: with_mips(checker(64, 64, 8)?),
            panels: vec![
                ("accum:1", aa(FilterMode::Trilinear, "accum:1")),
                ("accum:4", aa(FilterMode::Trilinear, "accum:4")),
                ("accum:16", aa(FilterMode::Trilinear, "accum:16")),
                ("accum:64", aa(FilterMode::Trilinear, "accum:64")),
            ],
            zoom: 2,
            bumps: vec![],
        },
    ];
    v.extend(bump_artifacts()?);
    Ok(v)
}

fn run(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let renderer = Renderer::new(0).map_err(|e| e.to_string())?;
    for a in artifacts().map_err(|e| e.to_string())? {
        let mut images = Vec::with_capacity(a.panels.len());
        let mut names = Vec::with_capacity(a.panels.len());
        for (k, (name, o)) in a.panels.iter().enumerate() {
            let material = match a.bumps.get(k).and_then(Option::as_ref) {
                Some(b) => Material::bumped(&a.texture, b.maps()),
                None => Material::from(&a.texture),
            };
            let render = || renderer.render(&a.scene, material, o).map_err(|e| format!("{} {name}: {e}", a.file));
            render()?;
            // The second frame, timed (the first warms caches and pools).
            let start = std::time::Instant::now();
            let img = render()?;
            names.push(format!("{name} {:.1} ms", start.elapsed().as_secs_f64() * 1e3));
            images.push(enlarged(&img, a.zoom));
        }
        let path = dir.join(a.file);
        side_by_side(&images, GAP, [255, 255, 255, 255])
            .save_png(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{} [{}]: {}", path.display(), names.join(" | "), a.what);
    }
    Ok(())
}

// ---------------------------------------------------------------- bump mapping

/// Side of the procedural brick textures (texels).
const BRICK_SIDE: u32 = 256;

/// A small integer hash (per-brick variation, noise), in [0, 1).
fn hash(x: u32, y: u32, seed: u32) -> f64 {
    let mut h = x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1_e995);
    h ^= h >> 15;
    f64::from(h & 0xffff) / 65536.0
}

/// Running-bond bricks of 64 x 32 texels (4 x 8 per 256-texel period) at
/// texel `(x, y)`: `(brick column, brick row, distance to the nearest
/// mortar line in texels)`; distance 0 is mortar.
fn brick_at(x: u32, y: u32) -> (u32, u32, f64) {
    let (bw, bh, mortar) = (64u32, 32u32, 3.0);
    let row = y / bh;
    let xs = (x + if row % 2 == 1 { bw / 2 } else { 0 }) % BRICK_SIDE;
    let (fx, fy) = (f64::from(xs % bw) + 0.5, f64::from(y % bh) + 0.5);
    let edge = fx.min(f64::from(bw) - fx).min(fy).min(f64::from(bh) - fy);
    (xs / bw, row, (edge - mortar).max(0.0))
}

/// Brick height in [0, 1]: mortar 0.1, faces 0.8 with a 4-texel bevel and
/// a little pitting.
fn brick_height(x: u32, y: u32) -> f64 {
    let (_, _, d) = brick_at(x, y);
    if d == 0.0 {
        return 0.1 + 0.05 * hash(x, y, 3);
    }
    let bevel = (d / 4.0).min(1.0);
    0.1 + 0.7 * bevel - 0.08 * hash(x / 2, y / 2, 7)
}

/// The brick colour texture: red-brown bricks varying per brick, grey mortar.
fn brick_colour() -> texrast::Result<Texture> {
    Texture::from_fn(BRICK_SIDE, BRICK_SIDE, ColorEncoding::Linear, |x, y| {
        let (bx, by, d) = brick_at(x, y);
        if d == 0.0 {
            return [150, 145, 135, 255];
        }
        let v = 0.8 + 0.2 * hash(bx, by, 1) + 0.06 * (hash(x, y, 2) - 0.5);
        let c = |k: f64| (k * v).clamp(0.0, 255.0) as u8;
        [c(190.0), c(95.0), c(70.0), 255]
    })
}

fn brick_heights() -> texrast::Result<HeightMap> {
    let data: Vec<u16> = (0..BRICK_SIDE)
        .flat_map(|y| (0..BRICK_SIDE).map(move |x| (brick_height(x, y) * 65535.0).round() as u16))
        .collect();
    let mut m = HeightMap::from_unorm16(BRICK_SIDE, BRICK_SIDE, &data)?;
    m.build_mips();
    Ok(m)
}

/// du/dv from the brick heights' central differences (wrapping), 8 bit:
/// the relief's slope bends the reflection.
fn brick_dudv() -> texrast::Result<DudvMap> {
    let n = BRICK_SIDE;
    let h = |x: i64, y: i64| brick_height(x.rem_euclid(n as i64) as u32, y.rem_euclid(n as i64) as u32);
    let q = |d: f64| (128.0 + (d * 4.0).clamp(-1.0, 1.0) * 127.0).round() as u16;
    let texels: Vec<[u16; 3]> = (0..n as i64)
        .flat_map(|y| (0..n as i64).map(move |x| (x, y)))
        .map(|(x, y)| [q(h(x - 1, y) - h(x + 1, y)), q(h(x, y - 1) - h(x, y + 1)), 255])
        .collect();
    let mut m = DudvMap::from_channels(n, n, 8, &texels, false)?;
    m.build_mips();
    Ok(m)
}

/// An environment map: a sky from deep blue (t = 0) to pale orange (t =
/// 1) behind a grid of bright window frames, so a bent lookup shows.
fn sky() -> texrast::Result<Texture> {
    let (w, h) = (256u32, 256u32);
    Texture::from_fn(w, h, ColorEncoding::Linear, |x, y| {
        let t = f64::from(y) / f64::from(h);
        let sky = [40.0 + 200.0 * t, 80.0 + 120.0 * t, 200.0 - 90.0 * t];
        let frame = x % 32 < 3 || y % 32 < 3;
        let c = if frame { [250.0, 250.0, 235.0] } else { sky };
        [c[0] as u8, c[1] as u8, c[2] as u8, 255]
    })
}

/// `light` at azimuth `deg` (0: towards +u, 90: towards +v) and elevation
/// `elev` degrees in the tangent frame.
fn light_at(deg: f64, elev: f64) -> [f64; 3] {
    let (a, e) = (deg.to_radians(), elev.to_radians());
    [a.cos() * e.cos(), a.sin() * e.cos(), e.sin()]
}

fn bump_artifacts() -> texrast::Result<Vec<Artifact>> {
    let bricks = with_mips(brick_colour()?);
    let heights = brick_heights()?;
    let dudv = brick_dudv()?;
    let env = with_mips(sky()?);
    let emboss = |deg: f64| Emboss::new(3.0, light_at(deg, 40.0), 0.15);
    // A wall seen at 50 degrees, environment coordinates = uv / 2 (the
    // reflection moves slower than the bricks).
    let wall = grazing_plane(WIDTH, HEIGHT, 50.0, 1.5, Wrap::both(WrapMode::Repeat))?;
    let st = wall.triangles().iter().map(|t| t.map(|v| [v.uv[0] * 0.5, v.uv[1] * 0.5])).collect();
    let wall = wall.with_env_coords(st)?;
    let embm = Embm::new([[0.08, 0.0], [0.0, 0.08]], 0.45, None)?;
    // The far floor: light grey, so the shading alone shows.
    let grey = with_mips(Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [220, 220, 220, 255])?);
    let far = |mode: &str| -> texrast::Result<(&'static str, RenderOptions)> {
        let name = match mode {
            "bilinear" => "bilinear",
            "trilinear" => "trilinear",
            _ => "aniso16",
        };
        Ok((name, opts(mode.parse()?)))
    };
    let far_emboss = BumpTextures::Emboss(heights.clone(), Emboss::new(4.0, light_at(45.0, 35.0), 0.15)?);
    let lights = [("light +u", 0.0), ("light +v", 90.0), ("light -u", 180.0), ("light -v", 270.0)];
    Ok(vec![
        Artifact {
            file: "bump_methods.png",
            what: "one brick wall, trilinear: flat (the base texture alone), emboss (height gradients \
                   bend the normal, light from the upper left of the texture), EMBM (the height slopes as \
                   du/dv bend the reflection of a sky with window frames, reflect 0.45)",
            scene: wall,
            texture: bricks.clone(),
            panels: vec![
                ("flat", opts(FilterMode::Trilinear)),
                ("emboss", opts(FilterMode::Trilinear)),
                ("embm", opts(FilterMode::Trilinear)),
            ],
            zoom: 1,
            bumps: vec![
                None,
                Some(BumpTextures::Emboss(heights.clone(), emboss(225.0)?)),
                Some(BumpTextures::Embm(dudv, env, embm)),
            ],
        },
        Artifact {
            file: "bump_far.png",
            what: "an embossed brick floor to the horizon on a grey base: bilinear takes level-0 \
                   gradients everywhere, so the distance sparkles with bright and dark pixels; trilinear \
                   reads the gradients of the mip levels and fades to the flat shade; aniso16 keeps \
                   relief further out without the sparkle",
            scene: tiled_floor(WIDTH, HEIGHT, 1, 4, 25.0, 0.25)?,
            texture: grey,
            panels: vec![far("bilinear")?, far("trilinear")?, far("aniso16")?],
            zoom: 1,
            bumps: vec![Some(far_emboss.clone()), Some(far_emboss.clone()), Some(far_emboss)],
        },
        Artifact {
            file: "bump_light.png",
            what: "the light moving around the relief (azimuth 0, 90, 180, 270 degrees in the tangent \
                   frame, 40 degrees up), bricks magnified 2x, trilinear: the lit and shadowed bevels swap \
                   sides as the light turns",
            scene: magnified_quad(WIDTH / 2, HEIGHT / 2, 0.5, BRICK_SIDE, 0.0)?,
            texture: bricks,
            panels: lights.iter().map(|&(n, _)| (n, opts(FilterMode::Trilinear))).collect(),
            zoom: 2,
            bumps: lights
                .iter()
                .map(|&(_, deg)| emboss(deg).map(|p| Some(BumpTextures::Emboss(heights.clone(), p))))
                .collect::<texrast::Result<_>>()?,
        },
    ])
}
