//! The `render` example as a command: SCENES.md's JSON line on success, one
//! clear message on bad input, and `--out` left exactly as it was.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn render_exe() -> PathBuf {
    // target/<profile>/deps/render_cli-<hash> -> target/<profile>/examples/render
    let mut p = std::env::current_exe().unwrap();
    p.pop();
    p.pop();
    p.push("examples");
    p.push(if cfg!(windows) { "render.exe" } else { "render" });
    p
}

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn run(args: &[&str]) -> Output {
    Command::new(render_exe()).args(args).output().expect("render example is built by cargo test")
}

fn tmp(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("render_cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn renders_a_scene_and_prints_the_json_line() {
    let out = tmp("texel_grid.png");
    let _ = std::fs::remove_file(&out);
    let scene = assets().join("peers/texel_grid.json");
    let o = run(&[scene.to_str().unwrap(), "--mode", "trilinear", "--out", out.to_str().unwrap(), "--frames", "2", "--threads", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let j: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!(j["scene"], "texel_grid");
    assert_eq!(j["mode"], "trilinear");
    assert_eq!(j["aa"], "none");
    assert_eq!(j["lod"], "blur");
    assert_eq!((j["width"].as_u64(), j["height"].as_u64()), (Some(256), Some(192)));
    assert_eq!((j["triangles"].as_u64(), j["frames"].as_u64(), j["threads"].as_u64()), (Some(2), Some(2), Some(2)));
    for k in ["median_ms", "min_ms", "mip_ms"] {
        assert!(j[k].as_f64().unwrap() >= 0.0, "{k}");
    }
    assert!(j["mip_ms"].as_f64().unwrap() > 0.0, "trilinear builds a chain");
    let img = image::open(&out).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (256, 192));
}

fn assert_fails_cleanly(args: &[&str], out: &Path, needle: &str) {
    std::fs::write(out, b"stale").unwrap();
    let o = run(args);
    assert!(!o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains(needle), "stderr {err:?} lacks {needle:?}");
    assert_eq!(err.trim_end().lines().count(), 1, "one message: {err:?}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(std::fs::read(out).unwrap(), b"stale", "a failed run leaves --out as it was");
    assert_no_temporary_files_beside(out);
}

/// A command line clap rejects: exit code 2, clap's message (first line
/// naming the problem), --out untouched.
fn assert_rejected_by_the_parser(args: &[&str], out: &Path, needle: &str) {
    std::fs::write(out, b"stale").unwrap();
    let o = run(args);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.lines().next().unwrap().contains(needle), "stderr {err:?} lacks {needle:?} on its first line");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(std::fs::read(out).unwrap(), b"stale", "a rejected command line leaves --out as it was");
}

/// No `.NAME.tmp*` left in the directory of `out` after a run.
fn assert_no_temporary_files_beside(out: &Path) {
    let prefix = format!(".{}.tmp", out.file_name().unwrap().to_str().unwrap());
    for entry in std::fs::read_dir(out.parent().unwrap()).unwrap() {
        let name = entry.unwrap().file_name();
        assert!(!name.to_str().unwrap().starts_with(&prefix), "temporary file {name:?} left beside --out");
    }
}

#[test]
fn a_failed_run_keeps_a_non_png_file_at_out() {
    let out = tmp("notes.txt");
    std::fs::write(&out, b"precious\n").unwrap();
    let o = run(&["nosuch.json", "--mode", "point", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&out).unwrap(), b"precious\n", "notes.txt must survive a failed run");
    assert_no_temporary_files_beside(&out);
}

#[test]
fn a_failed_run_keeps_the_png_of_an_earlier_successful_run() {
    let out = tmp("earlier.png");
    let o = out.to_str().unwrap();
    let scene = assets().join("peers/texel_grid.json");
    let ok = run(&[scene.to_str().unwrap(), "--mode", "point", "--out", o, "--frames", "1"]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let before = std::fs::read(&out).unwrap();
    assert!(before.starts_with(b"\x89PNG"), "the first run wrote a PNG");
    // A render failure (missing scene), a parse failure (bad mode) and a
    // failure after the scene loaded (missing texture) all leave it alone.
    let no_tex = tmp("earlier_no_texture.json");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&no_tex, text.replace("grid256x192.png", "missing.png")).unwrap();
    for args in [
        vec!["nosuch.json", "--mode", "point", "--out", o],
        vec![scene.to_str().unwrap(), "--mode", "cubic", "--out", o],
        vec![no_tex.to_str().unwrap(), "--mode", "point", "--out", o],
    ] {
        let failed = run(&args);
        assert!(!failed.status.success(), "{args:?} should fail");
        assert_eq!(std::fs::read(&out).unwrap(), before, "{args:?} changed the earlier PNG");
    }
    assert_no_temporary_files_beside(&out);
}

#[test]
fn bad_input_exits_non_zero_with_one_message_and_no_png() {
    let good = assets().join("peers/texel_grid.json");
    let good = good.to_str().unwrap();
    let out = tmp("bad.png");
    let o = out.to_str().unwrap();
    assert_rejected_by_the_parser(&[good, "--mode", "cubic", "--out", o], &out, "cubic");
    assert_fails_cleanly(&["/nonexistent/scene.json", "--mode", "point", "--out", o], &out, "scene.json");

    let nan = tmp("nan.json");
    let text = std::fs::read_to_string(assets().join("peers/texel_grid.json")).unwrap().replacen("0.5", "NaN", 1);
    std::fs::write(&nan, text).unwrap();
    assert_fails_cleanly(&[nan.to_str().unwrap(), "--mode", "point", "--out", o], &out, "line");

    let truncated = tmp("truncated.json");
    let text = std::fs::read_to_string(assets().join("peers/texel_grid.json")).unwrap();
    std::fs::write(&truncated, &text[..text.len() / 2]).unwrap();
    assert_fails_cleanly(&[truncated.to_str().unwrap(), "--mode", "point", "--out", o], &out, "truncated");

    let no_tex = tmp("no_texture.json");
    std::fs::write(&no_tex, text.replace("grid256x192.png", "missing.png")).unwrap();
    assert_fails_cleanly(&[no_tex.to_str().unwrap(), "--mode", "point", "--out", o], &out, "missing.png");

    let corrupt_dir = tmp("textures");
    std::fs::create_dir_all(&corrupt_dir).unwrap();
    std::fs::write(corrupt_dir.join("grid256x192.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let corrupt = tmp("corrupt.json");
    std::fs::write(&corrupt, &text).unwrap();
    assert_fails_cleanly(&[corrupt.to_str().unwrap(), "--mode", "point", "--out", o], &out, "grid256x192.png");

    let huge = tmp("huge.json");
    std::fs::write(&huge, text.replace("\"width\": 256", "\"width\": 100000")).unwrap();
    assert_fails_cleanly(&[huge.to_str().unwrap(), "--mode", "point", "--out", o], &out, "100000");

    assert_rejected_by_the_parser(&[good, "--mode", "point", "--out", o, "--frames", "0"], &out, "frames");
}

#[test]
fn a_missing_required_argument_is_named_with_the_usage_line() {
    let scene = assets().join("scenes/fan.json");
    let o = run(&[scene.to_str().unwrap(), "--mode", "point"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.starts_with("render: error: the following required arguments were not provided:"), "{err}");
    assert!(err.contains("--out <OUT>"), "the missing argument is named: {err}");
    assert!(err.contains("Usage: render"), "the usage line is shown: {err}");
    assert!(o.stdout.is_empty());
}

#[test]
fn help_points_at_the_scene_format_in_the_repository() {
    let o = run(&["--help"]);
    assert!(o.status.success());
    let help = String::from_utf8(o.stdout).unwrap();
    assert!(help.contains("docs/scene-format.md"), "{help}");
    assert!(!help.contains("SCENES.md"), "{help}");
    assert!(help.contains("--encode-srgb"), "{help}");
    assert!(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md").is_file());
}

#[test]
fn threads_zero_means_one_per_core_as_the_library_does() {
    let out = tmp("threads0.png");
    let scene = assets().join("peers/texel_grid.json");
    let o = run(&[scene.to_str().unwrap(), "--mode", "point", "--out", out.to_str().unwrap(), "--frames", "1", "--threads", "0"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_str(String::from_utf8(o.stdout).unwrap().lines().last().unwrap()).unwrap();
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    assert_eq!(j["threads"].as_u64(), Some(cores as u64));
    assert_eq!(j["threads"].as_u64(), Some(texrast::Renderer::new(0).unwrap().threads() as u64));
}

#[test]
fn json_times_are_rounded_to_four_decimals_without_float_noise() {
    let out = tmp("rounded.png");
    let scene = assets().join("peers/texel_grid.json");
    let o = run(&[scene.to_str().unwrap(), "--mode", "trilinear", "--out", out.to_str().unwrap(), "--frames", "3"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let line = String::from_utf8(o.stdout).unwrap().lines().last().unwrap().to_string();
    for key in ["median_ms", "min_ms", "mip_ms"] {
        let at = line.find(&format!("\"{key}\":")).unwrap_or_else(|| panic!("{key} in {line}")) + key.len() + 3;
        let value: String = line[at..].chars().take_while(|c| c.is_ascii_digit() || *c == '.' || *c == 'e' || *c == '-').collect();
        let decimals = value.split_once('.').map_or(0, |(_, d)| d.len());
        assert!(decimals <= 4 && !value.contains('e'), "{key} = {value} in {line}");
    }
}

#[test]
fn a_missing_texture_is_named_as_the_scene_texture_with_its_path() {
    let scene = tmp("textures_missing.json");
    let text = std::fs::read_to_string(assets().join("peers/texel_grid.json")).unwrap();
    std::fs::write(&scene, text.replace("grid256x192.png", "nothere.png")).unwrap();
    let out = tmp("textures_missing.png");
    let o = run(&[scene.to_str().unwrap(), "--mode", "point", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8(o.stderr).unwrap();
    assert!(err.contains("the scene's texture (field `texture`)"), "{err}");
    assert!(err.contains("nothere.png") && err.contains("cannot be read"), "{err}");
}

/// A 4x4 texture of one colour on a screen-aligned 4x4 quad: one texel per
/// pixel, so point sampling returns the texel itself.
fn one_colour_scene(name: &str, rgba: [u8; 4]) -> PathBuf {
    let tex = tmp(&format!("{name}.png"));
    image::RgbaImage::from_pixel(4, 4, image::Rgba(rgba)).save(&tex).unwrap();
    let scene = tmp(&format!("{name}.json"));
    let json = format!(
        r#"{{"name": "{name}", "width": 4, "height": 4, "texture": "{name}.png", "wrap": "clamp",
            "triangles": [[[-1, 1, 0, 1, 0, 0], [1, 1, 0, 1, 1, 0], [1, -1, 0, 1, 1, 1]],
                          [[-1, 1, 0, 1, 0, 0], [1, -1, 0, 1, 1, 1], [-1, -1, 0, 1, 0, 1]]]}}"#
    );
    std::fs::write(&scene, json).unwrap();
    scene
}

#[test]
fn encode_srgb_gives_back_an_srgb_texel_and_the_default_stays_linear() {
    let scene = one_colour_scene("srgb_red", [230, 60, 40, 255]);
    let render_pixel = |extra: &[&str]| {
        let out = tmp("srgb_red_out.png");
        let mut args = vec![scene.to_str().unwrap(), "--mode", "point", "--out", out.to_str().unwrap(), "--frames", "1"];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(&out).unwrap().to_rgba8().get_pixel(1, 2).0
    };
    let near = |got: [u8; 4], want: [u8; 4]| got.iter().zip(want).all(|(&g, w)| g.abs_diff(w) <= 1);
    // Decoded and left linear (the format's rule): darker than the file.
    let linear = render_pixel(&["--srgb"]);
    assert!(near(linear, [202, 12, 5, 255]), "{linear:?}");
    // Decoded, then encoded before the one rounding: the texel again within
    // one step, the dark 40 included (linear 8-bit would give 38).
    let encoded = render_pixel(&["--srgb", "--encode-srgb"]);
    assert!(near(encoded, [230, 60, 40, 255]), "{encoded:?}");
    // Linear texels stay as they are without --encode-srgb.
    assert_eq!(render_pixel(&[]), [230, 60, 40, 255]);
}

/// `--isa` forces an instruction set: every set the CPU runs writes the
/// same PNG as `auto`, and a set it lacks (or an unknown name) fails with
/// a message naming it and leaves `--out` alone.
#[test]
fn isa_forces_a_set_with_the_same_image_and_refuses_one_the_cpu_lacks() {
    let scene = assets().join("peers/floor_grid.json");
    let render = |isa: &str, out: &Path| {
        run(&[scene.to_str().unwrap(), "--mode", "aniso16", "--out", out.to_str().unwrap(), "--frames", "1", "--isa", isa])
    };
    let auto = tmp("isa_auto.png");
    assert!(render("auto", &auto).status.success());
    let want = std::fs::read(&auto).unwrap();
    for isa in texrast::InstructionSet::CONCRETE {
        let out = tmp(&format!("isa_{isa}.png"));
        std::fs::write(&out, b"earlier").unwrap();
        let o = render(&isa.to_string(), &out);
        if isa.is_available() {
            assert!(o.status.success(), "{isa}: {}", String::from_utf8_lossy(&o.stderr));
            assert!(std::fs::read(&out).unwrap() == want, "{isa} wrote another image than auto");
        } else {
            assert!(!o.status.success(), "{isa} is not on this CPU but rendered");
            assert!(String::from_utf8_lossy(&o.stderr).contains(&isa.to_string()));
            assert_eq!(std::fs::read(&out).unwrap(), b"earlier");
        }
    }
    let o = render("avx3", &tmp("isa_unknown.png"));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("avx3"));
}

#[test]
fn every_aa_method_renders_and_bad_aa_values_are_refused_by_name() {
    let scene = assets().join("scenes/fan.json");
    let out = tmp("aa_fan.png");
    for aa in ["ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "ssaa:2.0", "msaa4", "msaa8", "msaa16", "mask16", "accum:08", "edge"] {
        let o = run(&[scene.to_str().unwrap(), "--mode", "trilinear", "--aa", aa, "--out", out.to_str().unwrap(), "--frames", "1", "--explain"]);
        assert!(o.status.success(), "{aa}: {}", String::from_utf8_lossy(&o.stderr));
        let stdout = String::from_utf8(o.stdout).unwrap();
        let lines: Vec<&str> = stdout.lines().collect();
        let j: serde_json::Value = serde_json::from_str(lines.last().unwrap()).unwrap();
        let normalised = aa.replace("2.0", "2").replace("08", "8");
        assert_eq!(j["aa"], normalised.as_str());
        assert!(j["sample_bytes"].as_u64().unwrap() > 0, "{aa} keeps samples");
        assert_eq!(j["bump"], "none");
        // --explain: the plan's lines come before the JSON line.
        assert!(lines.len() > 3 && lines.iter().any(|l| l.starts_with("aa: ")), "{aa}: {stdout}");
    }
    std::fs::write(&out, b"keep").unwrap();
    for bad in ["ssaa:0.5", "ssaa:1", "ssaa:nan", "ssaa:5", "accum:0", "accum:65", "fxaa"] {
        let o = run(&[scene.to_str().unwrap(), "--mode", "point", "--aa", bad, "--out", out.to_str().unwrap()]);
        assert!(!o.status.success(), "{bad} accepted");
        let err = String::from_utf8(o.stderr).unwrap();
        assert!(err.contains(&format!("'{bad}'")), "{bad}: {err}");
    }
    assert_eq!(std::fs::read(&out).unwrap(), b"keep");
}

/// A 4x4 one-texel-per-pixel scene with `bump` (JSON text) and vertices
/// of 6 numbers (8 with `s, t` = `u, v` when `embm`), beside a 4x4 base
/// texture, all in the test's temporary folder.
fn bump_scene(name: &str, bump: &str, embm: bool) -> PathBuf {
    image::RgbaImage::from_pixel(4, 4, image::Rgba([90, 160, 220, 255])).save(tmp(&format!("{name}_base.png"))).unwrap();
    let v = |x: i32, y: i32, u: i32, w: i32| {
        if embm { format!("[{x}, {y}, 0, 1, {u}, {w}, {u}, {w}]") } else { format!("[{x}, {y}, 0, 1, {u}, {w}]") }
    };
    let (a, b, c, d) = (v(-1, 1, 0, 0), v(1, 1, 1, 0), v(1, -1, 1, 1), v(-1, -1, 0, 1));
    let json = format!(
        r#"{{"name": "{name}", "width": 4, "height": 4, "texture": "{name}_base.png", "wrap": "clamp",
            "bump": {bump},
            "triangles": [[{a}, {b}, {c}], [{a}, {c}, {d}]]}}"#
    );
    let scene = tmp(&format!("{name}.json"));
    std::fs::write(&scene, json).unwrap();
    scene
}

#[test]
fn bump_texture_errors_name_the_field_and_leave_out_alone() {
    let out = tmp("bump_bad.png");
    let o = out.to_str().unwrap();
    // Maps that exist: a gray height map, an RGB du/dv map, an env map.
    image::GrayImage::from_pixel(4, 4, image::Luma([128])).save(tmp("bump_h.png")).unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([128, 128, 255])).save(tmp("bump_d.png")).unwrap();
    image::RgbaImage::from_pixel(8, 8, image::Rgba([255, 255, 255, 255])).save(tmp("bump_env.png")).unwrap();
    std::fs::write(tmp("bump_corrupt.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let cases = [
        ("bump_no_height", r#"{"method": "emboss", "height": "bump_nothere_h.png", "light": [0, 0, 1]}"#, false, "bump.height", "bump_nothere_h.png"),
        ("bump_corrupt_height", r#"{"method": "emboss", "height": "bump_corrupt.png", "light": [0, 0, 1]}"#, false, "bump.height", "cannot be decoded"),
        ("bump_no_dudv", r#"{"method": "embm", "dudv": "bump_nothere_d.png", "env": "bump_env.png", "matrix": [[0.1, 0], [0, 0.1]]}"#, true, "bump.dudv", "bump_nothere_d.png"),
        ("bump_gray_dudv", r#"{"method": "embm", "dudv": "bump_h.png", "env": "bump_env.png", "matrix": [[0.1, 0], [0, 0.1]]}"#, true, "bump.dudv", "RGB or RGBA"),
        ("bump_no_env", r#"{"method": "embm", "dudv": "bump_d.png", "env": "bump_nothere_e.png", "matrix": [[0.1, 0], [0, 0.1]], "luminance": [1, 0]}"#, true, "bump.env", "bump_nothere_e.png"),
    ];
    for (name, bump, embm, field, needle) in cases {
        let scene = bump_scene(name, bump, embm);
        for mode in ["point", "trilinear"] {
            let args = [scene.to_str().unwrap(), "--mode", mode, "--out", o, "--frames", "1", "--srgb"];
            assert_fails_cleanly(&args, &out, &format!("(field `{field}`)"));
            assert_fails_cleanly(&args, &out, needle);
        }
    }
}

#[test]
fn bad_bump_objects_and_vertex_counts_are_refused_by_name() {
    let out = tmp("bump_bad_scene.png");
    let o = out.to_str().unwrap();
    let embm = r#"{"method": "embm", "dudv": "d.png", "env": "e.png", "matrix": [[0.1, 0], [0, 0.1]]}"#;
    let emboss = r#"{"method": "emboss", "height": "h.png", "light": [0, 0, 1]}"#;
    let cases = [
        ("bump_unknown_key", r#"{"method": "emboss", "height": "h.png", "light": [0, 0, 1], "shine": 2}"#, false, "unknown key `bump.shine`"),
        ("bump_other_key", r#"{"method": "emboss", "height": "h.png", "light": [0, 0, 1], "reflect": 0.5}"#, false, "`bump.reflect` is a key of the embm method"),
        ("bump_unknown_method", r#"{"method": "phong", "height": "h.png"}"#, false, "unknown bump method \"phong\""),
        ("bump_low_light", r#"{"method": "emboss", "height": "h.png", "light": [0, 1, -0.5]}"#, false, "bump.light"),
        ("bump_ambient", r#"{"method": "emboss", "height": "h.png", "light": [0, 0, 1], "ambient": 2}"#, false, "bump.ambient 2 is outside [0, 1]"),
        ("bump_six_in_embm", embm, false, "triangle 0 vertex 0 has 6 numbers, but an embm scene needs 8"),
        ("bump_eight_in_emboss", emboss, true, "triangle 0 vertex 0 has 8 numbers, expected 6"),
    ];
    for (name, bump, eight, needle) in cases {
        let scene = bump_scene(name, bump, eight);
        assert_fails_cleanly(&[scene.to_str().unwrap(), "--mode", "point", "--out", o], &out, needle);
    }
}
