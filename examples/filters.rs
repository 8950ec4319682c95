//! Renders one floor to the horizon with every filter mode and writes
//! `<mode>.png` for each plus `filters_sheet.png`, all modes side by side,
//! each tile labelled with its mode's name.
//!
//! ```text
//! cargo run --release --example filters -- OUT_DIR
//! ```
//!
//! The floor carries a coarse 64x64 grid texture (`scenes::grid_texture`),
//! so near the camera it is magnified about 10 times (point shows texel
//! blocks, bilinear blurs them) while towards the horizon it is minified
//! strongly and at a grazing angle (no mips: aliasing and moire;
//! trilinear: grey blur; anisotropic and EWA: sharp lines further out).

use std::path::Path;
use std::process::ExitCode;
use texrast::gallery::{sheet, tiled_floor};
use texrast::scenes::grid_texture;
use texrast::{FilterMode, RenderOptions, Renderer};

/// Size of each render.
const WIDTH: u32 = 640;
/// Height of each render.
const HEIGHT: u32 = 480;
/// Contact-sheet columns.
const SHEET_COLUMNS: usize = 4;
/// Pixels between the sheet's tiles.
const GAP: u32 = 4;

#[path = "common/out_dir.rs"]
mod out_dir;
#[path = "common/labels.rs"]
mod labels;

/// Height of the mode names drawn on the sheet, pixels.
const LABEL_SIZE: u32 = 28;

fn main() -> ExitCode {
    out_dir::main_with_out_dir("filters", run)
}

fn run(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let scene = tiled_floor(WIDTH, HEIGHT, 1, 4, 25.0, 0.45).map_err(|e| e.to_string())?;
    let mut texture = grid_texture(64, 64).map_err(|e| e.to_string())?;
    texture.build_mips();
    let renderer = Renderer::new(0).map_err(|e| e.to_string())?;
    let modes = FilterMode::all();
    let mut images = Vec::with_capacity(modes.len());
    for &mode in &modes {
        let image = renderer
            .render(&scene, &texture, &RenderOptions::with_mode(mode))
            .map_err(|e| format!("{mode}: {e}"))?;
        let path = dir.join(format!("{mode}.png"));
        image.save_png(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("{}: floor with a 64x64 grid texture, filter {mode}", path.display());
        images.push(image);
    }
    let sheet_img = sheet(&images, SHEET_COLUMNS, GAP, [255, 255, 255, 255]);
    // Each tile's mode name in its top-left corner.
    let names: Vec<(i32, i32, String)> = modes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let (col, row) = ((k % SHEET_COLUMNS) as u32, (k / SHEET_COLUMNS) as u32);
            ((col * (WIDTH + GAP)) as i32 + 6, (row * (HEIGHT + GAP)) as i32 + 6, m.to_string())
        })
        .collect();
    let sheet_img = labels::draw_labels(&sheet_img, &names, LABEL_SIZE)?;
    let path = dir.join("filters_sheet.png");
    sheet_img.save_png(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let legend: Vec<String> = modes
        .chunks(SHEET_COLUMNS)
        .enumerate()
        .map(|(r, row)| {
            let names: Vec<String> = row.iter().map(|m| m.to_string()).collect();
            format!("row {}: {}", r + 1, names.join(" | "))
        })
        .collect();
    println!(
        "{}: all {} modes, {} per row, left to right: {}",
        path.display(),
        modes.len(),
        SHEET_COLUMNS,
        legend.join("; ")
    );
    Ok(())
}
