//! Renders a scene file (docs/scene-format.md) to a PNG and prints timings
//! as JSON.
//!
//! ```text
//! cargo run --release --example render -- SCENE.json --mode MODE --out OUT.png \
//!     [--aa AA] [--lod MODEL] [--lod-granularity G] [--interp I] [--srgb] \
//!     [--encode-srgb] [--frames N] [--threads N] [--isa SET]
//! ```
//! The last line on stdout is one JSON object (docs/scene-format.md). Bad input exits
//! non-zero with one message on stderr and leaves `--out` as it was.

use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;
use texrast::{
    AaMode, ColorEncoding, FilterMode, InstructionSet, Interpolation, LodGranularity, LodModel, Material,
    OutputEncoding, RenderOptions, Renderer,
};

#[derive(Parser, Debug)]
#[command(
    about = "Render a texrast scene file to a PNG",
    after_help = "The scene format, the options and the JSON line are described in docs/scene-format.md \
                  in the texrast repository."
)]
struct Args {
    /// The scene file (JSON, see docs/scene-format.md).
    scene: PathBuf,
    /// Filter mode: point, bilinear, mip_point, mip_bilinear, mip_linear,
    /// trilinear, aniso2, aniso4, aniso8, aniso16, ewa.
    #[arg(long)]
    mode: FilterMode,
    /// Output PNG (replaced only when the render succeeds; a failed run
    /// leaves whatever is there untouched).
    #[arg(long)]
    out: PathBuf,
    /// Anti-aliasing.
    #[arg(long, default_value = "none")]
    aa: AaMode,
    /// LOD model: blur, sharp, lockheed, exact.
    #[arg(long, default_value = "blur")]
    lod: LodModel,
    /// LOD granularity: pixel, quad, triangle.
    #[arg(long = "lod-granularity", default_value = "pixel")]
    lod_granularity: LodGranularity,
    /// Interpolation: perspective or affine.
    #[arg(long, default_value = "perspective")]
    interp: Interpolation,
    /// Decode texels from sRGB (the output stays linear unless
    /// --encode-srgb is given, so it looks darker than the texture).
    #[arg(long)]
    srgb: bool,
    /// Encode the output image to sRGB for display (GL_FRAMEBUFFER_SRGB);
    /// without it the PNG holds linear values, as comparisons require.
    #[arg(long = "encode-srgb")]
    encode_srgb: bool,
    /// Timed frames after one warm-up frame (1..=100000).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    frames: u32,
    /// Worker threads, 0..=256; 0 (the default) means one per core, as
    /// Renderer::new(0) does.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=256))]
    threads: Option<u32>,
    /// Instruction set of the fast paths: auto (the widest this CPU has),
    /// portable, sse4.1, avx2, avx512, avx512vnni; one the CPU lacks is an
    /// error. Every set gives the same image.
    #[arg(long, default_value = "auto")]
    isa: InstructionSet,
    /// Print the render plan (what the render builds, what it leaves out,
    /// and why) on the lines before the JSON line.
    #[arg(long)]
    explain: bool,
    /// Tile side in pixels (1..=16384); the image does not depend on it,
    /// the sample storage does.
    #[arg(long = "tile-size", default_value_t = texrast::framebuffer::TILE_SIZE,
          value_parser = clap::value_parser!(u32).range(1..=16384))]
    tile_size: u32,
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) if e.use_stderr() => {
            // clap's whole message (what is wrong, the missing arguments'
            // names, the usage line). A parse error never touches --out.
            eprint!("render: {}", e.render());
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help and --version.
            print!("{e}");
            return ExitCode::SUCCESS;
        }
    };
    match run(&args) {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Whatever is at --out stays exactly as it was: the PNG is
            // written to a temporary file beside it and renamed over it
            // only on success (Image::save_png).
            eprintln!("render: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> texrast::Result<String> {
    let file = texrast::scene_file::load_scene(&args.scene)?;
    let encoding = if args.srgb { ColorEncoding::Srgb } else { ColorEncoding::Linear };
    let mut texture = file.load_texture(encoding)?;
    // The bump maps (docs/scene-format.md, "Bump mapping"): `--srgb`
    // decodes the environment map, never heights or du/dv.
    let mut bump = file.load_bump(encoding)?;
    let opts = RenderOptions {
        mode: args.mode,
        lod_model: args.lod,
        aa: args.aa,
        granularity: args.lod_granularity,
        interp: args.interp,
        output: if args.encode_srgb { OutputEncoding::Srgb } else { OutputEncoding::Linear },
        isa: args.isa,
        tile_size: args.tile_size,
        ..RenderOptions::default()
    };
    let plan = texrast::plan::RenderPlan::for_options(&opts);
    // Every texture the draw samples gets its own chain; mip_ms is their sum.
    let mip_ms = if plan.needs_mips {
        let mut built = texture.build_mips();
        if let Some(b) = bump.as_mut() {
            built += b.build_mips();
        }
        built.as_secs_f64() * 1e3
    } else {
        0.0
    };
    let material = match &bump {
        Some(b) => Material::bumped(&texture, b.maps()),
        None => Material::from(&texture),
    };
    let renderer = Renderer::new(args.threads.unwrap_or(0) as usize)?;
    let scene = &file.scene;
    // Warm-up frame, then the timed ones into the same image (as a GPU
    // redraws its framebuffer); the last image is written.
    let mut image = renderer.render(scene, material, &opts)?;
    let mut times = Vec::with_capacity(args.frames as usize);
    let mut sample_bytes = 0;
    let mut last = None;
    for _ in 0..args.frames {
        let start = Instant::now();
        let report = renderer.render_frame(scene, material, &opts, &mut image)?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        sample_bytes = sample_bytes.max(report.sample_bytes);
        last = Some(report);
    }
    image.save_png(&args.out)?;
    if let (true, Some(report)) = (args.explain, &last) {
        for line in report.plan.explain() {
            println!("{line}");
        }
    }
    times.sort_by(f64::total_cmp);
    let n = times.len();
    let median = if n % 2 == 0 { 0.5 * (times[n / 2 - 1] + times[n / 2]) } else { times[n / 2] };
    Ok(serde_json::json!({
        "scene": scene.name(),
        "mode": args.mode.to_string(),
        "aa": args.aa.to_string(),
        "lod": args.lod.to_string(),
        "width": scene.width(),
        "height": scene.height(),
        "triangles": scene.triangles().len(),
        "frames": args.frames,
        "threads": renderer.threads(),
        "median_ms": round_ms(median),
        "min_ms": round_ms(times[0]),
        "mip_ms": round_ms(mip_ms),
        "bump": file.bump_method().to_string(),
        "sample_bytes": sample_bytes,
    })
    .to_string())
}

/// Milliseconds rounded to 4 decimals (0.1 microsecond), so the JSON line
/// reads `1.8734`, not `1.8734229999999998`.
fn round_ms(ms: f64) -> f64 {
    (ms * 1e4).round() / 1e4
}
