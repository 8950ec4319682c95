//! Scene files on disk: the public peer examples load, and file-level
//! errors name the file.
#![cfg(feature = "scene")]

use std::path::{Path, PathBuf};
use texrast::scene_file::{load_scene, parse_scene, write_scene};
use texrast::texture::load_png;
use texrast::{ColorEncoding, Error, Wrap, WrapMode};

/// The repo's copy of the peer examples (tests must not need ../shared).
fn peers_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/peers")
}

/// The shared original, when it is checked out beside the repo.
fn shared_peers_dir() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/peers/examples/"
    ))
}

#[test]
fn texel_grid_example_loads_with_its_texture() {
    let f = load_scene(&peers_dir().join("texel_grid.json")).unwrap();
    let s = &f.scene;
    assert_eq!((s.name(), s.width(), s.height()), ("texel_grid", 256, 192));
    assert_eq!(s.wrap(), Wrap::both(WrapMode::Clamp));
    assert_eq!(s.clear(), [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(s.triangles().len(), 2);
    assert_eq!(s.triangles()[0][1].clip, [1.0, 1.0, 0.5, 1.0]);
    assert_eq!(s.triangles()[0][1].uv, [1.0, 0.0]);
    assert_eq!(f.texture_path, peers_dir().join("textures/grid256x192.png"));
    let t = load_png(&f.texture_path, ColorEncoding::Linear).unwrap();
    assert_eq!((t.size().width(), t.size().height()), (256, 192));
}

#[test]
fn floor_grid_example_loads_with_its_npot_texture() {
    let f = load_scene(&peers_dir().join("floor_grid.json")).unwrap();
    let s = &f.scene;
    assert_eq!((s.name(), s.width(), s.height()), ("floor_grid", 640, 480));
    assert_eq!(s.wrap(), Wrap::both(WrapMode::Repeat));
    assert_eq!(s.clear(), [0.1, 0.1, 0.1, 1.0]);
    assert_eq!(s.triangles().len(), 8);
    assert_eq!(s.triangles()[0][0].clip[0], -291.4532089345751);
    let t = load_png(&f.texture_path, ColorEncoding::Linear).unwrap();
    assert_eq!((t.size().width(), t.size().height()), (300, 200));
}

#[test]
fn repo_copies_of_peer_examples_match_shared_ones_when_present() {
    let shared = shared_peers_dir();
    if !shared.is_dir() {
        eprintln!("skipped: {} is not checked out", shared.display());
        return;
    }
    for name in ["texel_grid.json", "floor_grid.json"] {
        let a = load_scene(&peers_dir().join(name)).unwrap();
        let b = load_scene(&shared.join(name)).unwrap();
        assert_eq!(a.scene, b.scene, "{name}");
        assert_eq!(
            std::fs::read(&a.texture_path).unwrap(),
            std::fs::read(&b.texture_path).unwrap()
        );
    }
}

#[test]
fn missing_file_is_an_io_error_naming_the_path() {
    let p = peers_dir().join("no_such_scene.json");
    let e = load_scene(&p).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e:?}");
    assert!(e.to_string().contains("no_such_scene.json"), "{e}");
}

#[test]
fn malformed_file_error_names_the_file_and_place() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scene_file_errors");
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &[u8], &str); 4] = [
        (
            "truncated.json",
            b"{\n  \"name\": \"x\",\n  \"width\": 4,",
            "ends too early (truncated file?): input ended at line 3",
        ),
        (
            "nan.json",
            b"{\"name\": \"x\", \"width\": NaN}",
            "line 1 column 24: `NaN` is not a JSON number",
        ),
        ("binary.json", b"{\"name\": \"\xff\"}", "not UTF-8 text"),
        (
            "extra.json",
            b"{\"name\": \"x\", \"bump_map\": 1}",
            "unknown field `bump_map`",
        ),
    ];
    for (file, bytes, expected) in cases {
        let p = dir.join(file);
        std::fs::write(&p, bytes).unwrap();
        let e = load_scene(&p).unwrap_err();
        assert!(matches!(e, Error::InvalidScene(_)), "{e:?}");
        let msg = e.to_string();
        assert!(
            msg.starts_with(&format!("invalid scene: {}: ", p.display())),
            "{msg}"
        );
        assert!(msg.contains(expected), "{msg}");
    }
}

#[test]
fn peer_example_survives_write_and_reload() {
    let f = load_scene(&peers_dir().join("floor_grid.json")).unwrap();
    let json = write_scene(&f.scene, "textures/grid300x200.png");
    let back = parse_scene(&json, &peers_dir()).unwrap();
    assert_eq!(back, f);
}

#[test]
fn generated_scene_set_loads_with_every_texture() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let mut names = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let f = load_scene(&path).unwrap();
            assert_eq!(
                Some(f.scene.name()),
                path.file_stem().and_then(|s| s.to_str())
            );
            load_png(&f.texture_path, ColorEncoding::Linear).unwrap();
            names.push(f.scene.name().to_string());
        }
    }
    names.sort();
    for required in [
        "floor_grid",
        "mirror_npot",
        "near_plane_crossing",
        "plane_grazing",
        "ramp16_magnified",
        "texel_grid",
        "tunnel",
    ] {
        assert!(
            names.iter().any(|n| n == required),
            "{required} missing from {names:?}"
        );
    }
    let tunnel = load_scene(&dir.join("tunnel.json")).unwrap();
    assert_eq!(tunnel.scene.triangles().len(), 5760);
    let pair = load_scene(&dir.join("wrap_mirror_clamp.json")).unwrap();
    assert_eq!(
        pair.scene.wrap(),
        Wrap {
            u: WrapMode::Mirror,
            v: WrapMode::Clamp
        }
    );
}

#[test]
fn generated_texel_grid_equals_the_peer_example() {
    let ours =
        load_scene(&Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/texel_grid.json"))
            .unwrap();
    let peer = load_scene(&peers_dir().join("texel_grid.json")).unwrap();
    assert_eq!(ours.scene, peer.scene);
    let a = load_png(&ours.texture_path, ColorEncoding::Linear).unwrap();
    let b = load_png(&peer.texture_path, ColorEncoding::Linear).unwrap();
    assert_eq!(a.levels()[0], b.levels()[0]);
}

fn scene_format_doc() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md")).unwrap()
}

#[test]
fn scene_format_doc_examples_load_with_their_textures() {
    let doc = scene_format_doc();
    let docs_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    let mut loaded = 0;
    for block in doc.split("```json\n").skip(1) {
        let json = &block[..block.find("```").expect("json block closes")];
        let file = parse_scene(json, &docs_dir).unwrap_or_else(|e| panic!("docs example does not load: {e}\n{json}"));
        file.load_texture(ColorEncoding::Linear).unwrap();
        assert!(!file.scene.triangles().is_empty());
        loaded += 1;
    }
    assert!(loaded >= 2, "the doc lost its scene examples ({loaded})");
}

#[test]
fn scene_format_doc_describes_every_field_the_loader_accepts() {
    let doc = scene_format_doc();
    let table = &doc[doc.find("### Fields").unwrap()..doc.find("### Vertices").unwrap()];
    // The first cells of the table's rows, e.g. "`width`, `height`".
    let first_cells: Vec<&str> = table.lines().filter(|l| l.starts_with("| `")).filter_map(|l| l.split('|').nth(1)).collect();
    for field in texrast::scene_file::SCENE_FIELDS {
        let name = format!("`{field}`");
        assert!(first_cells.iter().any(|c| c.contains(&name)), "docs/scene-format.md's field table lacks {field}");
    }
    // And an unknown field is rejected, as the doc says.
    let json = std::fs::read_to_string(peers_dir().join("texel_grid.json")).unwrap().replacen('{', "{\"colour\": 1,", 1);
    assert!(parse_scene(&json, &peers_dir()).unwrap_err().to_string().contains("colour"));
}

#[test]
fn a_missing_scene_texture_error_says_it_is_the_scene_texture_and_names_the_path() {
    let json = std::fs::read_to_string(peers_dir().join("texel_grid.json")).unwrap().replace("grid256x192.png", "nothere.png");
    let file = parse_scene(&json, &peers_dir()).unwrap();
    let err = file.load_texture(ColorEncoding::Linear).unwrap_err();
    assert!(matches!(err, Error::SceneTexture { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.starts_with("the scene's texture (field `texture`) "), "{msg}");
    assert!(msg.contains("nothere.png: cannot be read: "), "{msg}");
    assert_eq!(msg.matches("nothere.png").count(), 1, "the path once: {msg}");
}

#[test]
fn srgb_output_encoding_returns_an_srgb_texel_at_one_texel_per_pixel() {
    use texrast::*;
    let tex = Texture::from_fn(4, 4, ColorEncoding::Srgb, |_, _| [230, 60, 40, 255]).unwrap();
    let v = |x: f64, y: f64, u: f64, w: f64| Vertex::from_array([x, y, 0.0, 1.0, u, w]);
    let (a, b, c, d) = (v(-1.0, 1.0, 0.0, 0.0), v(1.0, 1.0, 1.0, 0.0), v(1.0, -1.0, 1.0, 1.0), v(-1.0, -1.0, 0.0, 1.0));
    let scene = Scene::new("red", 4, 4, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], vec![[a, b, c], [a, c, d]]).unwrap();
    let linear = RenderOptions::with_mode(FilterMode::Point);
    assert_eq!(linear.output, OutputEncoding::Linear, "linear is the default");
    let dark = render(&scene, &tex, &linear, 1).unwrap().pixel(1, 1);
    let encoded = render(&scene, &tex, &RenderOptions { output: OutputEncoding::Srgb, ..linear }, 1).unwrap().pixel(1, 1);
    let near = |got: [u8; 4], want: [u8; 4]| got.iter().zip(want).all(|(&g, w)| g.abs_diff(w) <= 1);
    assert!(near(dark, [202, 12, 5, 255]), "{dark:?}");
    // Blue 40 lies in the darkest range (see the next test): within 2 here.
    assert!(near([encoded[0], encoded[1], 40, 255], [230, 60, 40, 255]) && encoded[2].abs_diff(40) <= 2, "{encoded:?}");
}

#[test]
fn srgb_output_round_trips_every_srgb_byte_above_48_within_one_step() {
    use texrast::*;
    // A 256x1 ramp of sRGB bytes s at one texel per pixel, point sampled.
    let tex = Texture::from_fn(256, 1, ColorEncoding::Srgb, |x, _| [x as u8, x as u8, x as u8, 255]).unwrap();
    let v = |x: f64, y: f64, u: f64, w: f64| Vertex::from_array([x, y, 0.0, 1.0, u, w]);
    let (a, b, c, d) = (v(-1.0, 1.0, 0.0, 0.0), v(1.0, 1.0, 1.0, 0.0), v(1.0, -1.0, 1.0, 1.0), v(-1.0, -1.0, 0.0, 1.0));
    let scene = Scene::new("ramp", 256, 1, Wrap::both(WrapMode::Clamp), [0.0, 0.0, 0.0, 1.0], vec![[a, b, c], [a, c, d]]).unwrap();
    let opts = RenderOptions { output: OutputEncoding::Srgb, ..RenderOptions::with_mode(FilterMode::Point) };
    let image = render(&scene, &tex, &opts, 1).unwrap();
    for s in 0..=255u8 {
        let got = image.pixel(u32::from(s), 0)[0];
        let bound = if s > 48 { 1 } else { 6 };
        assert!(got.abs_diff(s) <= bound, "sRGB byte {s} came out as {got} (bound {bound})");
    }
    assert_eq!(image.pixel(255, 0), [255, 255, 255, 255]);
}

/// assets/scenes/bump_*.json (examples/make_scenes.rs) load to exactly the
/// report's built-in bump scenes, so the peers' renders of the files are
/// scored against the truth of the scenes the report renders.
#[test]
fn bump_scene_files_match_the_report_fixtures() {
    use texrast::BumpTextures;
    use texrast::scenes::{
        brick_height_map, brick_texture, bump_embm_params, bump_embm_scene, bump_emboss_params, bump_emboss_scene,
        sky_texture, water_texture, wave_dudv_map,
    };
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let f = load_scene(&dir.join("bump_emboss.json")).unwrap();
    assert_eq!(f.scene, bump_emboss_scene(320, 240).unwrap());
    let base = f.load_texture(ColorEncoding::Linear).unwrap();
    assert_eq!(base.reference_image(), brick_texture(128).unwrap().reference_image());
    let Some(BumpTextures::Emboss(h, p)) = f.load_bump(ColorEncoding::Linear).unwrap() else { panic!() };
    assert_eq!(h.texture().reference_image(), brick_height_map(128).unwrap().texture().reference_image());
    let want = bump_emboss_params().unwrap();
    assert_eq!((p.scale, p.ambient), (want.scale, want.ambient));
    assert!(p.light.iter().zip(want.light).all(|(a, b)| (a - b).abs() < 1e-15));

    let f = load_scene(&dir.join("bump_embm.json")).unwrap();
    assert_eq!(f.scene, bump_embm_scene(320, 240).unwrap());
    let base = f.load_texture(ColorEncoding::Linear).unwrap();
    assert_eq!(base.reference_image(), water_texture(64).unwrap().reference_image());
    let Some(BumpTextures::Embm(d, env, p)) = f.load_bump(ColorEncoding::Linear).unwrap() else { panic!() };
    let want = wave_dudv_map(64).unwrap();
    assert_eq!(d.texture().reference_image(), want.texture().reference_image());
    assert_eq!(
        d.luminance_image(),
        want.luminance_image()
    );
    assert_eq!(env.reference_image(), sky_texture(128, 64).unwrap().reference_image());
    assert_eq!(p, bump_embm_params().unwrap());
}
