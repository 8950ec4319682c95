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
    assert_fails_cleanly(&[good, "--mode", "cubic", "--out", o], &out, "cubic");
    assert_fails_cleanly(&[good, "--mode", "point", "--out", o, "--aa", "msaa4"], &out, "not supported yet");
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

    assert_fails_cleanly(&[good, "--mode", "point", "--out", o, "--frames", "0"], &out, "frames");
}
