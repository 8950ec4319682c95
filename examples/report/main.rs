//! Error against run time (issue #4): renders a set of scenes in every
//! filter mode, LOD model and anti-aliasing method the renderer supports,
//! times them, compares them with the ground truth and writes a report.
//!
//! ```text
//! cargo run --release --example report -- --out report/ \
//!     [--scenes default|SCENE.json...] [--edge-scenes SCENE.json...] \
//!     [--frames N] [--threads N] [--quick] \
//!     [--truth-max-grid N] [--flip-ppd PPD] [--peer NAME=DIR ...] [--no-images]
//! ```
//!
//! With `--peer`, the peers' PNGs of the same scenes (named as
//! ../shared/peers/render.py writes them) are scored against the same truth
//! and report.md gains "Against the peers": every default-option mode next
//! to the peer SCENES.md judges it against (peers.rs; `tools/peer_truth.py`
//! renders the peers and runs this).
//!
//! Writes into `--out`: `report.md` (a table per scene and findings computed
//! from the numbers), `report.csv`, `report.json`, `error_vs_time_<scene>.png`
//! (RMSE against median frame time, log time axis, Pareto front as a line),
//! `diff_<scene>_<config>.png` (|render - truth| x 4), `render_<scene>_<config>.png`
//! and `truth_<scene>.png`. The default scene set is generated in code
//! (src/scenes.rs) and small enough that the whole report, truth included,
//! runs in a few minutes on two cores. It includes two bump-mapped scenes,
//! `bump_emboss` and `bump_embm` (`examples/make_scenes.rs` writes them as
//! scene files for the peers), scored against the bump truth
//! (`render_truth_material`) in every filter mode; scene files with a
//! `bump` load their maps. FLIP is computed when the crate is
//! built with `--features flip`; without it the column shows "-".

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use texrast::reference::{
    Truth, TruthMaterial, TruthOptions, compare, difference_image, render_truth, render_truth_material,
};
use texrast::scenes::{
    brick_height_map, brick_texture, bump_embm_params, bump_embm_scene, bump_emboss_params, bump_emboss_scene, checker,
    edge_scene, floor_plane, grazing_plane, grid_texture, sky_texture, textured_quad, tunnel, water_texture,
    wave_dudv_map,
};
use texrast::{
    AaMode, BumpMethod, BumpTextures, ColorEncoding, FilterMode, LodModel, Material, RenderOptions, Renderer, Scene,
    Texture, Wrap, WrapMode,
};

type Res<T> = std::result::Result<T, Box<dyn std::error::Error>>;

#[path = "../common/labels.rs"]
mod labels;

/// Radius in pixels of the Pareto front's circles; labels keep clear of it.
const FRONT_MARKER: i32 = 7;

/// The smallest RMSE the plot's log axis shows (identical images sit here).
const ERR_FLOOR: f64 = 1e-2;

/// Gain of the difference images: a 1/255 error shows as 4/255.
const DIFF_GAIN: f64 = 4.0;

mod peers;

#[derive(Parser, Debug)]
#[command(about = "Error against run time of every texrast filter mode against the ground truth")]
struct Args {
    /// Output folder (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// `default` (the built-in set) or scene files (JSON, see SCENES.md).
    #[arg(long, num_args = 1.., default_value = "default")]
    scenes: Vec<String>,
    /// Scene files rendered as edge scenes: every anti-aliasing method
    /// (trilinear) instead of every filter mode; added to `--scenes`.
    #[arg(long, num_args = 1..)]
    edge_scenes: Vec<String>,
    /// Timed frames per configuration after one warm-up frame (1..=1000).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    frames: u32,
    /// Render threads (1..=256); the truth always uses every core.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=256))]
    threads: u32,
    /// Half-size default scenes, 2 frames and a coarser truth (a smoke run).
    #[arg(long)]
    quick: bool,
    /// Grid side at which a truth pixel stops regardless (power of two, 8..=4096).
    #[arg(long, default_value_t = 64)]
    truth_max_grid: u32,
    /// A peer's PNGs to score against the same truth, as NAME=DIR (repeatable;
    /// `<scene name>__<mode>.png` as ../shared/peers/render.py writes them).
    #[arg(long)]
    peer: Vec<peers::PeerDir>,
    /// Write only report.md/csv/json and the plots, no render, difference or
    /// truth PNGs (they are large at full scene sizes).
    #[arg(long)]
    no_images: bool,
    /// FLIP pixels per degree (with `--features flip`).
    #[arg(long, default_value_t = 67.0)]
    flip_ppd: f32,
}

/// One scene of the report with its texture (mips built).
struct ReportScene {
    name: String,
    about: String,
    scene: Scene,
    texture: Texture,
    /// An edge scene: rendered with every anti-aliasing method (trilinear)
    /// instead of every filter.
    edges: bool,
    /// The bump maps (mips built) of a bump-mapped scene.
    bump: Option<BumpTextures>,
}

impl ReportScene {
    /// What the renderer draws.
    fn material(&self) -> Material<'_> {
        match &self.bump {
            Some(b) => Material::bumped(&self.texture, b.maps()),
            None => Material::from(&self.texture),
        }
    }

    fn method(&self) -> BumpMethod {
        self.bump.as_ref().map_or(BumpMethod::None, |b| b.maps().method())
    }

    /// The ground truth: the plain one, or the bump truth of the material.
    fn truth(&self, opts: &TruthOptions) -> texrast::Result<Truth> {
        if self.bump.is_some() {
            render_truth_material(&self.scene, &TruthMaterial::new(&self.material())?, opts)
        } else {
            render_truth(&self.scene, &self.texture.reference_image(), opts)
        }
    }
}

/// One way of rendering.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Config {
    mode: FilterMode,
    lod: LodModel,
    aa: AaMode,
}

impl Config {
    /// A file-name-safe label, e.g. `trilinear`, `trilinear_exact`.
    fn label(&self) -> String {
        let mut s = self.mode.to_string();
        if self.lod != LodModel::default() {
            write!(s, "_{}", self.lod).ok();
        }
        if self.aa != AaMode::None {
            // Without ':' (ssaa:1.5 -> ssaa1.5), so labels name files anywhere.
            write!(s, "_{}", self.aa.to_string().replace(':', "")).ok();
        }
        s
    }
}

/// One measured configuration of one scene.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    scene: String,
    width: u32,
    height: u32,
    mode: String,
    aa: String,
    lod: String,
    label: String,
    threads: usize,
    frames: u32,
    ms: f64,
    min_ms: f64,
    mpix_s: f64,
    rmse: f64,
    psnr: f64,
    max_err: f64,
    flip: Option<f64>,
    truth_residual: f64,
}

/// Truth summary of one scene.
#[derive(Debug, Clone, PartialEq)]
struct TruthInfo {
    scene: String,
    about: String,
    /// The bump method (`none`, `emboss`, `embm`).
    bump: String,
    width: u32,
    height: u32,
    seconds: f64,
    residual: f64,
    samples_per_pixel: f64,
    capped_pixels: u64,
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) if e.use_stderr() => {
            eprintln!("report: {}", e.to_string().lines().next().unwrap_or("bad arguments"));
            return ExitCode::from(2);
        }
        Err(e) => {
            print!("{e}");
            return ExitCode::SUCCESS;
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("report: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The configurations rendered for an edge scene: trilinear without
/// anti-aliasing and with every method (docs/scene-format.md's table),
/// and point and aniso16 without, for scale.
fn aa_configs() -> Vec<Config> {
    let base = |mode: &str, aa: &str| Config {
        mode: mode.parse().expect("mode name"),
        lod: LodModel::default(),
        aa: aa.parse().expect("aa name"),
    };
    let mut v = vec![base("point", "none"), base("aniso16", "none"), base("trilinear", "none")];
    for aa in ["ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "msaa4", "msaa8", "msaa16", "mask16", "accum:8", "edge"] {
        v.push(base("trilinear", aa));
    }
    v
}

/// The configurations rendered for every texture scene: each filter mode
/// with the default LOD model, the other LOD models with trilinear, and the
/// exact model with aniso16.
fn configs() -> Vec<Config> {
    let base = |mode, lod| Config { mode, lod, aa: AaMode::None };
    let mut v: Vec<Config> = FilterMode::all().into_iter().map(|m| base(m, LodModel::default())).collect();
    for lod in LodModel::all() {
        if lod != LodModel::default() {
            v.push(base(FilterMode::Trilinear, lod));
        }
    }
    if let Ok(aniso16) = "aniso16".parse::<FilterMode>() {
        v.push(base(aniso16, LodModel::Exact));
    }
    v
}

/// The built-in scene set (sizes halved with `quick`).
fn default_scenes(quick: bool) -> texrast::Result<Vec<ReportScene>> {
    let d = if quick { 2 } else { 1 };
    let repeat = Wrap::both(WrapMode::Repeat);
    let mut v = vec![
        ReportScene {
            name: "grazing_checker".into(),
            about: "plane at 15 degrees to the view, 256x256 checker of 8-texel cells repeated twice across".into(),
            scene: grazing_plane(320 / d, 240 / d, 15.0, 2.0, repeat)?,
            texture: checker(256, 256, 32)?,
            edges: false,
            bump: None,
        },
        ReportScene {
            name: "floor".into(),
            about: "the peers' floor_grid floor (yaw 25, 0.5 uv per unit) with the 300x200 grid texture".into(),
            scene: floor_plane(320 / d, 240 / d, 25.0, 0.5)?,
            texture: grid_texture(300, 200)?,
            edges: false,
            bump: None,
        },
        ReportScene {
            name: "minified_checker".into(),
            about: "screen-aligned quad at 5.3 texels per pixel of a 512x512 checker of 4-texel cells".into(),
            scene: textured_quad(160 / d, 120 / d, 5.3, texrast::TextureSize::new(512, 512)?, repeat, [0.0, 0.0])?,
            texture: checker(512, 512, 128)?,
            edges: false,
            bump: None,
        },
        ReportScene {
            name: "texel_quad".into(),
            about: "screen-aligned quad at one texel per pixel of the 256x192 grid texture (texel centres on pixel centres)"
                .into(),
            scene: textured_quad(
                256 / d,
                192 / d,
                1.0,
                texrast::TextureSize::new(256, 192)?,
                Wrap::both(WrapMode::Clamp),
                [0.0, 0.0],
            )?,
            texture: grid_texture(256, 192)?,
            edges: false,
            bump: None,
        },
        ReportScene {
            name: "tunnel".into(),
            about: "the peers' tunnel (96 x 30 segments, length 40) with a 256x256 grid texture".into(),
            scene: tunnel(320 / d, 240 / d, 96, 30, 40.0)?,
            texture: grid_texture(256, 256)?,
            edges: false,
            bump: None,
        },
        ReportScene {
            name: "edges".into(),
            about: "anti-aliasing: a tilted square, slivers and two triangles crossing in depth (scenes::edge_scene), \
                    64x64 checker of 8-texel cells once across"
                .into(),
            scene: edge_scene(320 / d, 240 / d)?,
            texture: checker(64, 64, 8)?,
            edges: true,
            bump: None,
        },
        ReportScene {
            name: "edges_coverage".into(),
            about: "the edge scene with one constant colour: each method's coverage error alone".into(),
            scene: edge_scene(320 / d, 240 / d)?,
            texture: Texture::from_fn(4, 4, ColorEncoding::Linear, |_, _| [230, 60, 40, 255])?,
            edges: true,
            bump: None,
        },
        ReportScene {
            name: "bump_emboss".into(),
            about: "emboss on the floor scene's floor (yaw 25, 0.5 uv per unit): a 128x128 brick tile, 8-bit heights, \
                    scale 4, light (0.4, -0.3, 0.87), ambient 0.15"
                .into(),
            scene: bump_emboss_scene(320 / d, 240 / d)?,
            texture: brick_texture(128)?,
            edges: false,
            bump: Some(BumpTextures::Emboss(brick_height_map(128)?, bump_emboss_params()?)),
        },
        ReportScene {
            name: "bump_embm".into(),
            about: "EMBM: water (64x64 base and 8-bit du/dv ripples with L) on a plane at 20 degrees reflecting a \
                    128x64 sky, (s, t) = (0.5 u + 0.1, 0.25 v + 0.2), matrix 0.08 I, reflect 0.6, luminance [1, 0]"
                .into(),
            scene: bump_embm_scene(320 / d, 240 / d)?,
            texture: water_texture(64)?,
            edges: false,
            bump: Some(BumpTextures::Embm(wave_dudv_map(64)?, sky_texture(128, 64)?, bump_embm_params()?)),
        },
    ];
    for s in &mut v {
        s.texture.build_mips();
        if let Some(b) = &mut s.bump {
            b.build_mips();
        }
    }
    Ok(v)
}

/// Scenes from files, appended to `v` (edge scenes with `edges`); names
/// from the file stem, made unique among all of `v`.
fn file_scenes(v: &mut Vec<ReportScene>, paths: &[String], edges: bool) -> texrast::Result<()> {
    for p in paths {
        let path = Path::new(p);
        let file = texrast::scene_file::load_scene(path)?;
        let mut texture = file.load_texture(ColorEncoding::Linear)?;
        texture.build_mips();
        let mut bump = file.load_bump(ColorEncoding::Linear)?;
        if let Some(b) = &mut bump {
            b.build_mips();
        }
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        let mut name = sanitize(&stem);
        let mut k = 2;
        while v.iter().any(|s| s.name == name) {
            name = format!("{}_{k}", sanitize(&stem));
            k += 1;
        }
        let about = match file.bump_method() {
            BumpMethod::None => format!("scene file {p}"),
            m => format!("scene file {p} ({m})"),
        };
        v.push(ReportScene { name, about, scene: file.scene, texture, edges, bump });
    }
    Ok(())
}

/// Letters, digits, `-` and `_` only (for file names).
fn sanitize(s: &str) -> String {
    s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

fn median(times: &mut [f64]) -> f64 {
    times.sort_by(f64::total_cmp);
    let n = times.len();
    if n == 0 {
        return f64::NAN;
    }
    if n.is_multiple_of(2) { 0.5 * (times[n / 2 - 1] + times[n / 2]) } else { times[n / 2] }
}

fn run(args: &Args) -> Res<()> {
    let truth_opts = TruthOptions { max_grid: args.truth_max_grid, ..TruthOptions::default() };
    truth_opts.validate()?;
    #[cfg(feature = "flip")]
    if !(args.flip_ppd.is_finite() && args.flip_ppd > 0.0) {
        return Err(format!("--flip-ppd {} must be finite and > 0", args.flip_ppd).into());
    }
    let mut scenes = if args.scenes.len() == 1 && args.scenes[0] == "default" {
        default_scenes(args.quick)?
    } else {
        if args.scenes.iter().any(|s| s == "default") {
            return Err("--scenes takes either `default` or scene files, not both".into());
        }
        let mut v = Vec::new();
        file_scenes(&mut v, &args.scenes, false)?;
        v
    };
    file_scenes(&mut scenes, &args.edge_scenes, true)?;
    for p in &args.peer {
        if !p.dir.is_dir() {
            return Err(format!("--peer {}: {} is not a folder", p.name, p.dir.display()).into());
        }
    }
    let frames = if args.quick { args.frames.min(2) } else { args.frames };
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    labels::register_font()?;

    let renderer = Renderer::new(args.threads as usize)?;
    let (texture_configs, edge_configs) = (configs(), aa_configs());
    let configs_of = |rs: &ReportScene| if rs.edges { &edge_configs } else { &texture_configs };
    let work: usize = scenes.iter().map(|rs| 1 + configs_of(rs).len() * (frames as usize + 1)).sum();
    let bar = ProgressBar::new(work as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .map_err(|e| format!("progress bar template: {e}"))?
            .progress_chars("=> "),
    );
    let say = |m: String| if bar.is_hidden() { eprintln!("{m}") } else { bar.println(m) };
    let load_before = load_average();
    let started = Instant::now();
    let mut rows = Vec::new();
    let mut truths = Vec::new();
    let mut peer_scores = Vec::new();
    for rs in &scenes {
        bar.set_message(format!("{}: truth", rs.name));
        let truth = rs.truth(&truth_opts)?;
        if !args.no_images {
            truth.save_png(args.out.join(format!("truth_{}.png", rs.name)))?;
        }
        let info = truth_info(rs, &truth);
        say(format!(
            "{}: truth {:.1} s, residual {:.3}, {:.0} samples/px, {} capped pixels",
            rs.name, info.seconds, info.residual, info.samples_per_pixel, info.capped_pixels
        ));
        truths.push(info);
        peer_scores.extend(peers::score(&args.peer, &rs.name, rs.scene.name(), &truth)?);
        bar.inc(1);
        bar.set_message(format!("{}: rendering", rs.name));
        let configs = configs_of(rs);
        let timed = time_configs(&renderer, rs, configs, frames, &bar)?;
        for (cfg, (image, ms, min_ms)) in configs.iter().zip(timed) {
            let mut row = evaluate(args, &renderer, rs, &truth, cfg, &image, ms, frames)?;
            row.min_ms = min_ms;
            rows.push(row);
        }
        let scene_rows: Vec<&Row> = rows.iter().filter(|r| r.scene == rs.name).collect();
        say(format!("{}: {}", rs.name, scene_findings(&scene_rows)));
        plot_error_vs_time(&args.out.join(format!("error_vs_time_{}.png", rs.name)), &rs.name, &scene_rows)?;
    }
    bar.finish_and_clear();
    let total = started.elapsed().as_secs_f64();

    let machine = format!(
        "{} cores; load average {} at the start, {} at the end",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        load_before,
        load_average()
    );
    let mut md = markdown(&rows, &truths, &truth_opts, renderer.threads(), frames, total, &machine);
    if !args.peer.is_empty() {
        md.push_str(&peer_section(&args.peer, &rows, &truths, &peer_scores));
    }
    write(&args.out.join("report.md"), &md)?;
    write(&args.out.join("report.csv"), &csv(&rows))?;
    write(&args.out.join("report.json"), &json(&rows, &truths, &peer_scores, total)?)?;
    eprintln!("report: {} rows in {:.0} s, written to {}", rows.len(), total, args.out.display());
    Ok(())
}

fn write(path: &Path, text: &str) -> Res<()> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()).into())
}

fn truth_info(rs: &ReportScene, truth: &Truth) -> TruthInfo {
    let s = truth.stats();
    TruthInfo {
        scene: rs.name.clone(),
        about: rs.about.clone(),
        bump: rs.method().to_string(),
        width: truth.width(),
        height: truth.height(),
        seconds: s.elapsed.as_secs_f64(),
        residual: truth.residual(),
        samples_per_pixel: s.total_samples as f64 / truth.pixels().len().max(1) as f64,
        capped_pixels: s.capped_pixels,
    }
}

/// Renders every configuration once (warm-up), then `frames` rounds of
/// every configuration in turn, so that a change in machine load during
/// the run slows all configurations alike; returns each one's last image
/// and median frame time in ms.
fn time_configs(
    renderer: &Renderer,
    rs: &ReportScene,
    configs: &[Config],
    frames: u32,
    bar: &ProgressBar,
) -> Res<Vec<(texrast::Image, f64, f64)>> {
    let opts: Vec<RenderOptions> = configs
        .iter()
        .map(|c| RenderOptions { mode: c.mode, lod_model: c.lod, aa: c.aa, ..RenderOptions::default() })
        .collect();
    let mut images = Vec::with_capacity(opts.len());
    for o in &opts {
        images.push(renderer.render(&rs.scene, rs.material(), o)?);
        bar.inc(1);
    }
    let mut times = vec![Vec::with_capacity(frames as usize); opts.len()];
    for _ in 0..frames {
        for (k, o) in opts.iter().enumerate() {
            let start = Instant::now();
            images[k] = renderer.render(&rs.scene, rs.material(), o)?;
            times[k].push(start.elapsed().as_secs_f64() * 1e3);
            bar.inc(1);
        }
    }
    Ok(images
        .into_iter()
        .zip(times.iter_mut())
        .map(|(image, t)| {
            let m = median(t);
            (image, m, t.first().copied().unwrap_or(f64::NAN))
        })
        .collect())
}

/// Metrics of one configuration's image against the truth; writes its
/// render and difference PNGs.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    args: &Args,
    renderer: &Renderer,
    rs: &ReportScene,
    truth: &Truth,
    cfg: &Config,
    image: &texrast::Image,
    ms: f64,
    frames: u32,
) -> Res<Row> {
    let stats = compare(image.as_bytes(), truth)?;
    #[cfg(feature = "flip")]
    let flip = Some(texrast::reference::flip::flip(image.as_bytes(), truth, args.flip_ppd)?.mean);
    #[cfg(not(feature = "flip"))]
    let flip = None;
    let label = cfg.label();
    if !args.no_images {
        image.save_png(args.out.join(format!("render_{}_{label}.png", rs.name)))?;
        let diff_path = args.out.join(format!("diff_{}_{label}.png", rs.name));
        difference_image(image.as_bytes(), truth, DIFF_GAIN)?
            .save(&diff_path)
            .map_err(|e| format!("{}: {e}", diff_path.display()))?;
    }
    let (w, h) = (rs.scene.width(), rs.scene.height());
    Ok(Row {
        scene: rs.name.clone(),
        width: w,
        height: h,
        mode: cfg.mode.to_string(),
        aa: cfg.aa.to_string(),
        lod: cfg.lod.to_string(),
        label,
        threads: renderer.threads(),
        frames,
        ms,
        min_ms: ms,
        mpix_s: f64::from(w) * f64::from(h) / (ms * 1e3),
        rmse: stats.rmse,
        psnr: stats.psnr,
        max_err: stats.max_abs,
        flip,
        truth_residual: truth.residual(),
    })
}

/// Indices of the points on the Pareto front of (time, error), both to be
/// minimised, in order of increasing time: a point is on the front when no
/// other point is at least as fast and at least as accurate and better in
/// one of the two. Points with a NaN coordinate are never on it.
fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).filter(|&i| !points[i].0.is_nan() && !points[i].1.is_nan()).collect();
    idx.sort_by(|&a, &b| points[a].0.total_cmp(&points[b].0).then(points[a].1.total_cmp(&points[b].1)));
    let mut front = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

/// A number for the table: `digits` decimals, or `-` when not finite.
fn num(x: f64, digits: usize) -> String {
    if x.is_finite() { format!("{x:.digits$}") } else { "-".into() }
}

fn flip_cell(f: Option<f64>) -> String {
    f.map_or_else(|| "-".into(), |x| format!("{x:.4}"))
}

/// The markdown table of one scene's rows, Pareto-front rows marked with `*`.
fn markdown_table(rows: &[&Row]) -> String {
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.ms, r.rmse)).collect();
    let front = pareto_front(&pts);
    let mut s = String::from(
        "| scene | mode | aa | lod | ms | Mpixels/s | RMSE | PSNR (dB) | max error | FLIP | truth residual |\n\
         |---|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for (i, r) in rows.iter().enumerate() {
        let mark = if front.contains(&i) { " *" } else { "" };
        writeln!(
            s,
            "| {} | {}{mark} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scene,
            r.mode,
            r.aa,
            r.lod,
            num(r.ms, 2),
            num(r.mpix_s, 1),
            num(r.rmse, 2),
            num(r.psnr, 2),
            num(r.max_err, 1),
            flip_cell(r.flip),
            num(r.truth_residual, 3)
        )
        .ok();
    }
    s
}

/// The row of `label` among `rows`.
fn find<'a>(rows: &[&'a Row], label: &str) -> Option<&'a Row> {
    rows.iter().copied().find(|r| r.label == label)
}

/// Findings for one scene, computed from its rows.
fn scene_findings(rows: &[&Row]) -> String {
    let mut s = String::new();
    let Some(best) = rows.iter().copied().min_by(|a, b| a.rmse.total_cmp(&b.rmse)) else {
        return s;
    };
    let worst = rows.iter().copied().max_by(|a, b| a.rmse.total_cmp(&b.rmse)).unwrap_or(best);
    if worst.rmse - best.rmse <= 0.01 * worst.rmse {
        write!(s, "Every configuration has the same RMSE ({:.2}): they render the same image.", best.rmse).ok();
        return s;
    }
    write!(
        s,
        "Closest to the truth: **{}** (RMSE {:.2}, {:.2} ms); farthest: {} (RMSE {:.2}).",
        best.label, best.rmse, best.ms, worst.label, worst.rmse
    )
    .ok();
    let pair = |a: &str, b: &str| find(rows, a).zip(find(rows, b));
    if let Some((p, t)) = pair("point", "trilinear") {
        write!(s, " point / trilinear RMSE = {:.2}x", ratio(p.rmse, t.rmse)).ok();
        if let Some(b) = find(rows, "bilinear") {
            write!(s, " (bilinear / trilinear {:.2}x)", ratio(b.rmse, t.rmse)).ok();
        }
        s.push('.');
    }
    if let Some((a, t)) = pair("aniso16", "trilinear") {
        write!(
            s,
            " aniso16 / trilinear: RMSE {:.2}x at {:.2}x the time.",
            ratio(a.rmse, t.rmse),
            ratio(a.ms, t.ms)
        )
        .ok();
    }
    if let Some((e, a)) = pair("ewa", "aniso16") {
        let cmp = if (e.rmse - a.rmse).abs() <= 0.01 * a.rmse {
            "ties with"
        } else if e.rmse < a.rmse {
            "beats"
        } else {
            "loses to"
        };
        write!(s, " ewa {cmp} aniso16 ({:.2} vs {:.2}) at {:.2}x its time.", e.rmse, a.rmse, ratio(e.ms, a.ms)).ok();
    }
    let flips: Vec<(&Row, f64)> = rows.iter().copied().filter_map(|r| Some((r, r.flip?))).collect();
    if let Some((fb, f)) = flips.iter().min_by(|a, b| a.1.total_cmp(&b.1)) {
        write!(s, " Lowest FLIP: {} ({f:.4}).", fb.label).ok();
    }
    let lods: Vec<&Row> = rows.iter().copied().filter(|r| r.mode == "trilinear" && r.aa == "none").collect();
    if let Some(bl) = lods.iter().min_by(|a, b| a.rmse.total_cmp(&b.rmse)) {
        write!(s, " Best LOD model for trilinear: {} (RMSE {:.2}).", bl.lod, bl.rmse).ok();
    }
    s
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { f64::NAN }
}

/// The 1-minute load average (Linux), or `?`.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "?".into())
}

fn markdown(
    rows: &[Row],
    truths: &[TruthInfo],
    topts: &TruthOptions,
    threads: usize,
    frames: u32,
    total_s: f64,
    machine: &str,
) -> String {
    let mut s = String::from("# texrast: error against run time\n\n");
    writeln!(
        s,
        "Generated by `cargo run --release --example report`. Times are the median of {frames} frames after one \
         warm-up frame on {threads} render thread(s), the configurations of a scene taking turns frame by frame \
         so that a change in machine load slows them alike ({machine}); Mpixels/s counts target pixels. Errors are against the \
         ground truth (SCENES.md, \"Ground truth and metrics\": the one-pixel box average of the bilinearly \
         reconstructed level 0; for a bump-mapped scene the box average of the pinned emboss or EMBM colour with \
         every map reconstructed bilinearly from level 0, \"Bump mapping\") in 8-bit units over RGB. The truth used tolerance {} and max grid {}; its residual \
         (RMSE between each pixel's last two refinement levels) bounds its own error. Rows marked `*` are on the \
         Pareto front of (time, RMSE). FLIP is the mean NVIDIA FLIP error (\"-\" when built without `--features flip`). \
         Difference images are |render - truth| x {DIFF_GAIN}. Whole run: {:.0} s.\n",
        topts.tolerance, topts.max_grid, total_s
    )
    .ok();
    s.push_str(
        "## Scenes and their truth\n\n| scene | size | bump | description | truth s | samples/px | capped px | residual |\n\
         |---|---|---|---|---:|---:|---:|---:|\n",
    );
    for t in truths {
        writeln!(
            s,
            "| {} | {}x{} | {} | {} | {:.1} | {:.0} | {} | {:.3} |",
            t.scene, t.width, t.height, t.bump, t.about, t.seconds, t.samples_per_pixel, t.capped_pixels, t.residual
        )
        .ok();
    }
    s.push('\n');
    for t in truths {
        let scene_rows: Vec<&Row> = rows.iter().filter(|r| r.scene == t.scene).collect();
        writeln!(s, "## {}\n\n![error against time](error_vs_time_{}.png)\n", t.scene, t.scene).ok();
        s.push_str(&markdown_table(&scene_rows));
        writeln!(s, "\n{}\n", scene_findings(&scene_rows)).ok();
    }
    s.push_str("## Findings\n\n");
    s.push_str(&overall_findings(rows, truths));
    s
}

/// "Against the peers": per scene, our default-option modes next to every
/// peer's image of the same mode, judged as SCENES.md says.
fn peer_section(peer_dirs: &[peers::PeerDir], rows: &[Row], truths: &[TruthInfo], scores: &[peers::PeerScore]) -> String {
    let mut s = String::from("## Against the peers

");
    let names: Vec<String> = peer_dirs.iter().map(|p| format!("{} ({})", p.name, p.dir.display())).collect();
    writeln!(
        s,
        "The peers' images ({}) scored against the same truth. SCENES.md asks for an RMSE at most {}x the \
         judged peer's in every mode with default options: llvmpipe's for point, bilinear, the mip modes and \
         trilinear, softpipe's anisoN for anisoN, softpipe's aniso16 (an EWA) for ewa; on bump-mapped scenes \
         llvmpipe's running the same formulas as GLSL shaders (../shared/peers/render.py) in the same mode, the \
         anisotropic ones included (its aniso16 for ewa); trilinear msaa4 against llvmpipe's trilinear_msaa4.\n",
        names.join(", "),
        peers::MAX_RATIO
    )
    .ok();
    let mut all = Vec::new();
    for t in truths {
        // Default options, and msaa4 (labelled as render.py names it).
        let ours: Vec<(&str, f64)> = rows
            .iter()
            .filter(|r| r.scene == t.scene && r.lod == LodModel::default().to_string())
            .filter(|r| r.aa == "none" || r.label == peers::MSAA4_MODE)
            .map(|r| (r.label.as_str(), r.rmse))
            .collect();
        let sc: Vec<peers::PeerScore> = scores.iter().filter(|p| p.scene == t.scene).cloned().collect();
        let bump = t.bump != BumpMethod::None.to_string();
        writeln!(s, "### {}\n\n{}", t.scene, peers::table(peer_dirs, &ours, &sc, bump)).ok();
        all.push((t.scene.clone(), ours, sc, bump));
    }
    let verdicts: Vec<(String, Vec<peers::Verdict<'_>>)> = all
        .iter()
        .map(|(scene, ours, sc, bump)| (scene.clone(), peers::verdicts(ours, sc, *bump)))
        .collect();
    writeln!(s, "{}\n", peers::summary(&verdicts)).ok();
    s
}

/// Findings across scenes: where each mode wins and the usual orderings.
fn overall_findings(rows: &[Row], truths: &[TruthInfo]) -> String {
    let mut s = String::new();
    let mut wins: Vec<(String, String)> = Vec::new();
    for t in truths {
        let scene_rows: Vec<&Row> = rows.iter().filter(|r| r.scene == t.scene).collect();
        if let Some(b) = scene_rows.iter().min_by(|a, b| a.rmse.total_cmp(&b.rmse)) {
            wins.push((t.scene.clone(), b.label.clone()));
            let by_flip = scene_rows
                .iter()
                .filter_map(|r| Some((r, r.flip?)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            // Only when the RMSE winner's FLIP is clearly (2%) worse.
            let clear = |fv: f64| b.flip.is_some_and(|bf| bf > 1.02 * fv);
            if let Some((f, fv)) = by_flip.filter(|(f, fv)| f.label != b.label && clear(*fv)) {
                writeln!(
                    s,
                    "- {}: FLIP ranks {} first ({fv:.4}), RMSE ranks {} first: the perceptual metric and the \
                     box truth disagree.",
                    t.scene, f.label, b.label
                )
                .ok();
            }
        }
        let get = |l: &str| find(&scene_rows, l).map(|r| r.rmse);
        if t.bump == BumpMethod::Emboss.to_string()
            && let (Some(b), Some(tr), Some(a)) = (get("bilinear"), get("trilinear"), get("aniso16"))
        {
            let verdict = if a <= 0.7 * b { "within" } else { "NOT within" };
            let lowest = [("bilinear", b), ("trilinear", tr), ("aniso16", a)]
                .into_iter()
                .min_by(|x, y| x.1.total_cmp(&y.1))
                .map_or("-", |x| x.0);
            writeln!(
                s,
                "- {}: emboss RMSE bilinear (level-0 gradients, the lecture's) {b:.2}, trilinear {tr:.2}, aniso16 \
                 {a:.2}: aniso16 / bilinear = {:.2}x, {verdict} the 0.7x issue #18 asks for; lowest of the three: \
                 {lowest}. Bilinear's level-0 gradients alias where the bricks are minified; the mip modes take \
                 gradients of averaged heights, which flattens the relief (the shading of an averaged normal is not \
                 the average of the shading), and trilinear {} bilinear here.",
                t.scene,
                ratio(a, b),
                if tr < b { "beats" } else { "loses to" }
            )
            .ok();
        }
        if let (Some(p), Some(tr)) = (get("point"), get("trilinear")) {
            let verdict = if p > tr { "point is worse than trilinear" } else { "point is NOT worse than trilinear" };
            writeln!(s, "- {}: {verdict} (RMSE {p:.2} vs {tr:.2}).", t.scene).ok();
        }
        if let (Some(a), Some(tr)) = (get("aniso16"), get("trilinear")) {
            let verdict = if a < tr { "aniso16 improves on trilinear" } else { "aniso16 does NOT improve on trilinear" };
            writeln!(s, "- {}: {verdict} (RMSE {a:.2} vs {tr:.2}).", t.scene).ok();
        }
    }
    s.push_str("- Lowest RMSE per scene: ");
    let w: Vec<String> = wins.iter().map(|(sc, l)| format!("{sc}: {l}")).collect();
    s.push_str(&w.join("; "));
    s.push_str(".\n");
    // Scenes where every configuration has the same error (e.g. one texel
    // per pixel, where every mode returns the texels themselves).
    for t in truths {
        let e: Vec<f64> = rows.iter().filter(|r| r.scene == t.scene).map(|r| r.rmse).collect();
        let (lo, hi) = e.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        if e.len() > 1 && hi - lo <= 0.01 * hi.max(1e-9) {
            writeln!(
                s,
                "- {}: every configuration has the same RMSE ({lo:.2}): they all return the same image, so the \
                 error is the difference between that image and the box truth, not a difference between modes \
                 (at one texel per pixel every mode returns the texels themselves, while the box truth is the \
                 texture filtered by [1, 6, 1] / 8).",
                t.scene
            )
            .ok();
        }
    }
    let ewa_vs: Vec<(f64, f64)> = truths
        .iter()
        .filter_map(|t| {
            let sr: Vec<&Row> = rows.iter().filter(|r| r.scene == t.scene).collect();
            Some((find(&sr, "ewa")?.rmse, find(&sr, "aniso16")?.rmse))
        })
        .collect();
    let losses = ewa_vs.iter().filter(|(e, a)| *e > 1.01 * a).count();
    let ties = ewa_vs.iter().filter(|(e, a)| (e - a).abs() <= 0.01 * a).count();
    if !ewa_vs.is_empty() {
        let (unit, lo, hi) = ewa_sigmas();
        writeln!(
            s,
            "- ewa has a higher RMSE than aniso16 on {losses} of {} scenes (within 1% on {ties}). The truth is a box of one pixel \
             (standard deviation {:.3} px per axis); ewa's truncated Gaussian (alpha {}) over a footprint of one \
             pixel radius has {unit:.3} px, and the one-texel reconstruction term it adds in the level chosen by the \
             minor axis (0.5 to 1 px there) widens that to {lo:.2} to {hi:.2} px across the minor axis: {:.1} to {:.1} \
             times the box. The wider filter removes detail (and the moire) that the box keeps, so it is farther \
             from the box truth although it aliases less.",
            ewa_vs.len(),
            1.0 / 12f64.sqrt(),
            texrast::sampler::EWA_ALPHA,
            lo * 12f64.sqrt(),
            hi * 12f64.sqrt()
        )
        .ok();
    }
    s
}

/// EWA's per-axis standard deviation, in units of the footprint radius:
/// without the reconstruction term, and with one level texel of 0.5 and 1
/// radius added in quadrature (the range over the minor axis).
fn ewa_sigmas() -> (f64, f64, f64) {
    // Per-axis variance of a radial weight w(r), r in [0, 1):
    // 0.5 * int w r^3 dr / int w r dr (midpoint rule).
    let n = 20_000;
    let (mut m2, mut m0) = (0.0, 0.0);
    for k in 0..n {
        let r = (k as f64 + 0.5) / n as f64;
        let w = texrast::sampler::ewa_weight(r * r);
        m2 += w * r * r * r;
        m0 += w * r;
    }
    let unit = (0.5 * m2 / m0).sqrt();
    (unit, unit * 1.25f64.sqrt(), unit * 2f64.sqrt())
}

fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "scene,width,height,mode,aa,lod,threads,frames,ms,min_ms,mpixels_per_s,rmse,psnr_db,max_error,flip,truth_residual\n",
    );
    for r in rows {
        writeln!(
            s,
            "{},{},{},{},{},{},{},{},{:.4},{:.4},{:.3},{:.4},{:.3},{:.2},{},{:.4}",
            r.scene,
            r.width,
            r.height,
            r.mode,
            r.aa,
            r.lod,
            r.threads,
            r.frames,
            r.ms,
            r.min_ms,
            r.mpix_s,
            r.rmse,
            r.psnr,
            r.max_err,
            r.flip.map_or_else(String::new, |f| format!("{f:.5}")),
            r.truth_residual
        )
        .ok();
    }
    s
}

fn json(rows: &[Row], truths: &[TruthInfo], peer_scores: &[peers::PeerScore], total_s: f64) -> Res<String> {
    let rows: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "scene": r.scene, "width": r.width, "height": r.height, "mode": r.mode, "aa": r.aa,
                "lod": r.lod, "threads": r.threads, "frames": r.frames, "median_ms": r.ms, "min_ms": r.min_ms,
                "mpixels_per_s": r.mpix_s, "rmse": r.rmse, "psnr_db": r.psnr, "max_error": r.max_err,
                "flip": r.flip, "truth_residual": r.truth_residual,
            })
        })
        .collect();
    let truths: Vec<serde_json::Value> = truths
        .iter()
        .map(|t| {
            serde_json::json!({
                "scene": t.scene, "about": t.about, "bump": t.bump, "width": t.width, "height": t.height,
                "seconds": t.seconds, "residual": t.residual, "samples_per_pixel": t.samples_per_pixel,
                "capped_pixels": t.capped_pixels,
            })
        })
        .collect();
    let peer_scores: Vec<serde_json::Value> = peer_scores
        .iter()
        .map(|p| {
            serde_json::json!({
                "scene": p.scene, "peer": p.peer, "mode": p.mode, "rmse": p.rmse, "psnr_db": p.psnr,
                "max_error": p.max_err,
            })
        })
        .collect();
    Ok(serde_json::to_string_pretty(&serde_json::json!({
        "total_seconds": total_s, "truths": truths, "rows": rows, "peers": peer_scores,
    }))?)
}

/// RMSE against median ms (log axis), every configuration labelled, the
/// Pareto front as a line.
fn plot_error_vs_time(path: &Path, scene: &str, rows: &[&Row]) -> Res<()> {
    use plotters::prelude::*;
    const W: u32 = 960;
    const H: u32 = 640;
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.ms, r.rmse)).filter(|p| p.0 > 0.0 && p.1.is_finite()).collect();
    if pts.is_empty() {
        return Ok(());
    }
    let (tmin, tmax) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    // RMSE on a log axis too (it spans two decades); zero errors sit at the floor.
    let pts: Vec<(f64, f64)> = pts.into_iter().map(|(t, e)| (t, e.max(ERR_FLOOR))).collect();
    let (emin, emax) = pts.iter().fold((f64::INFINITY, 0.0f64), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let plot_err = |e: DrawingAreaErrorKind<_>| format!("plot {}: {e}", path.display());
    let mut buf = vec![255u8; (W * H * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (W, H)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{scene}: error against time"), ("sans-serif", 24))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(60)
            .build_cartesian_2d((tmin / 1.3..tmax * 1.3).log_scale(), (emin / 1.3..emax * 1.3).log_scale())
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("median frame time (ms, log scale)")
            .y_desc("RMSE vs truth (8-bit units, log scale)")
            .label_style(("sans-serif", 15))
            .draw()
            .map_err(plot_err)?;
        let front: Vec<(f64, f64)> = pareto_front(&pts).into_iter().map(|i| pts[i]).collect();
        chart
            .draw_series(LineSeries::new(front.iter().copied(), RED.stroke_width(2)))
            .map_err(plot_err)?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
        chart
            .draw_series(front.iter().map(|&p| Circle::new(p, FRONT_MARKER, RED.stroke_width(2))))
            .map_err(plot_err)?;
        let shown: Vec<&&Row> = rows.iter().filter(|r| r.ms > 0.0 && r.rmse.is_finite()).collect();
        let at = |r: &Row| (r.ms, r.rmse.max(ERR_FLOOR));
        chart.draw_series(shown.iter().map(|r| Circle::new(at(r), 4, BLUE.filled()))).map_err(plot_err)?;
        // Labels placed in pixels so that none overlaps another or a point.
        let font = ("sans-serif", 13).into_font().color(&BLACK);
        let points: Vec<(i32, i32)> = shown.iter().map(|r| chart.backend_coord(&at(r))).collect();
        let sizes = shown
            .iter()
            .map(|r| root.estimate_text_size(&r.label, &font).map(|(w, h)| (w as i32, h as i32)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(plot_err)?;
        for (r, b) in shown.iter().zip(labels::place_labels(&points, &sizes, FRONT_MARKER)) {
            root.draw(&Text::new(r.label.clone(), (b.0, b.1), font.clone())).map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    let img = image::RgbImage::from_raw(W, H, buf).ok_or("plot buffer has the wrong size")?;
    img.save(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(label: &str, ms: f64, rmse: f64) -> Row {
        Row {
            scene: "s".into(),
            width: 4,
            height: 2,
            mode: label.split('_').next().unwrap_or(label).into(),
            aa: "none".into(),
            lod: "blur".into(),
            label: label.into(),
            threads: 1,
            frames: 5,
            ms,
            min_ms: ms,
            mpix_s: 8.0 / (ms * 1e3),
            rmse,
            psnr: texrast::reference::psnr(rmse),
            max_err: 2.0 * rmse,
            flip: None,
            truth_residual: 0.1,
        }
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points_in_time_order() {
        let pts = [(1.0, 10.0), (2.0, 5.0), (3.0, 6.0), (1.5, 12.0), (4.0, 1.0), (2.0, 5.0)];
        assert_eq!(pareto_front(&pts), vec![0, 1, 4]);
    }

    #[test]
    fn pareto_front_ignores_nan_and_handles_empty_input() {
        assert!(pareto_front(&[]).is_empty());
        assert_eq!(pareto_front(&[(f64::NAN, 1.0), (1.0, f64::NAN), (2.0, 3.0)]), vec![2]);
    }

    #[test]
    fn table_marks_the_front_and_shows_a_dash_without_flip() {
        let rows = [row("point", 1.0, 20.0), row("trilinear", 2.0, 5.0), row("bilinear", 3.0, 19.0)];
        let refs: Vec<&Row> = rows.iter().collect();
        let t = markdown_table(&refs);
        assert!(t.contains("| point * |"), "{t}");
        assert!(t.contains("| trilinear * |"), "{t}");
        assert!(t.contains("| bilinear |"), "{t}");
        assert!(t.lines().nth(2).is_some_and(|l| l.contains("| - |")), "{t}");
    }

    #[test]
    fn findings_name_the_best_mode_and_the_ratios() {
        let rows = [row("point", 1.0, 20.0), row("trilinear", 2.0, 5.0), row("aniso16", 6.0, 2.5), row("ewa", 12.0, 3.0)];
        let refs: Vec<&Row> = rows.iter().collect();
        let f = scene_findings(&refs);
        assert!(f.contains("**aniso16**"), "{f}");
        assert!(f.contains("point / trilinear RMSE = 4.00x"), "{f}");
        assert!(f.contains("aniso16 / trilinear: RMSE 0.50x at 3.00x the time"), "{f}");
        assert!(f.contains("ewa loses to aniso16"), "{f}");
    }

    #[test]
    fn edge_scenes_render_every_aa_method_once_with_file_safe_labels() {
        let c = aa_configs();
        for name in ["ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "msaa4", "msaa8", "msaa16", "mask16", "accum:8", "edge"] {
            let aa: AaMode = name.parse().unwrap();
            assert_eq!(c.iter().filter(|k| k.aa == aa).count(), 1, "{name}");
        }
        assert!(c.iter().all(|k| !k.label().contains(':')));
        assert!(c.iter().any(|k| k.label() == "trilinear_ssaa1.5"));
    }

    #[test]
    fn configs_cover_every_mode_and_lod_model_once() {
        let c = configs();
        for m in FilterMode::all() {
            assert!(c.iter().any(|k| k.mode == m && k.lod == LodModel::default()), "{m}");
        }
        for l in LodModel::all() {
            assert!(c.iter().any(|k| k.mode == FilterMode::Trilinear && k.lod == l), "{l}");
        }
        let mut labels: Vec<String> = c.iter().map(Config::label).collect();
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), c.len());
    }

    #[test]
    fn ewa_gaussian_is_wider_than_the_one_pixel_box() {
        let (unit, lo, hi) = ewa_sigmas();
        let bx = 1.0 / 12f64.sqrt();
        assert!(unit > bx && lo > 1.4 * bx && hi < 1.9 * bx, "{unit} {lo} {hi} vs {bx}");
    }

    #[test]
    fn findings_say_when_all_configurations_tie() {
        let rows = [row("point", 1.0, 5.0), row("trilinear", 2.0, 5.0)];
        let refs: Vec<&Row> = rows.iter().collect();
        assert!(scene_findings(&refs).contains("same RMSE (5.00)"));
    }

    #[test]
    fn csv_has_one_line_per_row_and_an_empty_flip_field_without_flip() {
        let rows = [row("point", 1.0, 20.0), row("trilinear", 2.0, 5.0)];
        let c = csv(&rows);
        assert_eq!(c.lines().count(), 3);
        assert!(c.lines().nth(1).is_some_and(|l| l.contains(",,")), "{c}");
    }
}
