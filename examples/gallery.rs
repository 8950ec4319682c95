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
    AaMode, ColorEncoding, FilterMode, Image, Interpolation, LodGranularity, LodModel, RenderOptions, Renderer,
    Scene, Texture, Wrap, WrapMode,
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
    Ok(vec![
        Artifact {
            file: "pixelization.png",
            what: "a 64x64 grid texture magnified 10x, turned 20 degrees: point shows square texel blocks and \
                   staircase edges, bilinear is smooth but blurry",
            scene: magnified_quad(WIDTH, HEIGHT, 0.1, 64, 20.0)?,
            texture: with_mips(grid_texture(64, 64)?),
            panels: vec![("point", opts(FilterMode::Point)), ("bilinear", opts(FilterMode::Bilinear))],
            zoom: 1,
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
        },
    ])
}

fn run(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let renderer = Renderer::new(0).map_err(|e| e.to_string())?;
    for a in artifacts().map_err(|e| e.to_string())? {
        let mut images = Vec::with_capacity(a.panels.len());
        let mut names = Vec::with_capacity(a.panels.len());
        for (name, o) in &a.panels {
            let render = || renderer.render(&a.scene, &a.texture, o).map_err(|e| format!("{} {name}: {e}", a.file));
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
