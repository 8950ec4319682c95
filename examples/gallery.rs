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
use texrast::gallery::{magnified_quad, perspective_quad, side_by_side, tiled_floor};
use texrast::scenes::{checker, grazing_plane, grid_texture};
use texrast::{
    FilterMode, Interpolation, LodGranularity, LodModel, RenderOptions, Renderer, Scene, Texture, Wrap, WrapMode,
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
        },
    ])
}

fn run(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let renderer = Renderer::new(0).map_err(|e| e.to_string())?;
    for a in artifacts().map_err(|e| e.to_string())? {
        let mut images = Vec::with_capacity(a.panels.len());
        for (name, o) in &a.panels {
            let img = renderer.render(&a.scene, &a.texture, o).map_err(|e| format!("{} {name}: {e}", a.file))?;
            images.push(img);
        }
        let path = dir.join(a.file);
        side_by_side(&images, GAP, [255, 255, 255, 255])
            .save_png(&path)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let names: Vec<&str> = a.panels.iter().map(|(n, _)| *n).collect();
        println!("{} [{}]: {}", path.display(), names.join(" | "), a.what);
    }
    Ok(())
}
