//! The README's library example, compiled and run as a test with its
//! output in a temporary folder and the scene given by absolute path (so it
//! does not depend on the current directory). .ci/run also builds it as a
//! crate outside the repository (tools/readme_crate.sh).

#[path = "../examples/readme.rs"]
mod readme;

#[test]
fn readme_library_example_runs_on_a_scene_given_by_absolute_path() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("readme_example");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("floor.png");
    let _ = std::fs::remove_file(&out);
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/peers/floor_grid.json");
    readme::run(&scene, &out).unwrap();
    assert_eq!(image::open(&out).unwrap().to_rgba8().dimensions(), (640, 480));
}

#[test]
fn readme_library_example_reports_a_missing_texture_by_display_not_debug() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("readme_example");
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("no_texture.json");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/peers/floor_grid.json")).unwrap();
    std::fs::write(&scene, text.replace("grid300x200.png", "nothere.png")).unwrap();
    let msg = readme::run(&scene, &dir.join("never.png")).unwrap_err().to_string();
    assert!(msg.contains("the scene's texture (field `texture`)") && msg.contains("nothere.png"), "{msg}");
    assert!(!msg.contains("Io {"), "{msg}");
}

#[test]
fn readme_example_file_matches_the_readme_text() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme.find("```rust\n").unwrap() + 8;
    let code = &readme[start..start + readme[start..].find("```\n").unwrap()];
    let file = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/readme.rs")).unwrap();
    let file = file.replace("pub fn ", "fn ");
    assert!(file.ends_with(code), "examples/readme.rs is out of date with README.md's rust block");
}

#[test]
fn readme_tables_are_the_generated_ones() {
    // Every `<!-- begin: FILE#HEADING -->` block must be a verbatim copy of
    // a table in FILE (tools/readme_tables.py writes them).
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let mut blocks = 0;
    for part in readme.split("<!-- begin: ").skip(1) {
        let (target, rest) = part.split_once(" -->\n").expect("marker closes on its line");
        let file = target.split('#').next().unwrap();
        let copied = &rest[..rest.find("<!-- end -->").expect("block has an end marker")];
        let source = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
        assert!(copied.lines().count() > 2, "{target}: table missing, run python3 tools/readme_tables.py");
        assert!(source.contains(copied), "README table {target} differs from {file}: run python3 tools/readme_tables.py");
        blocks += 1;
    }
    assert!(blocks >= 3, "README lost its generated tables ({blocks} found)");
}

#[test]
fn readme_help_and_crate_docs_point_at_the_repository_scene_format() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    assert!(readme.contains("docs/scene-format.md"), "README links the scene format");
    assert!(!readme.contains("../shared"), "README points outside the repository");
    let render = std::fs::read_to_string(format!("{root}/examples/render.rs")).unwrap();
    assert!(render.contains("docs/scene-format.md") && !render.contains("../shared"));
    let lib = std::fs::read_to_string(format!("{root}/src/lib.rs")).unwrap();
    assert!(lib.contains("docs/scene-format.md") && !lib.contains("../shared"));
    assert!(std::path::Path::new(&format!("{root}/docs/scene-format.md")).is_file());
}
