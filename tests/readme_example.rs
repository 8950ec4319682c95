//! The README's library example, compiled and run as a test (from the
//! crate root, where its relative paths point).

#[path = "../examples/readme.rs"]
mod readme;

#[test]
fn readme_library_example_runs() {
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    let out = std::path::Path::new("floor.png");
    readme::main().unwrap();
    assert!(out.exists());
    std::fs::remove_file(out).unwrap();
}

#[test]
fn readme_example_file_matches_the_readme_text() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let start = readme.find("```rust\n").unwrap() + 8;
    let code = &readme[start..start + readme[start..].find("```\n").unwrap()];
    let file = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/readme.rs")).unwrap();
    assert!(file.ends_with(&code.replace("fn main()", "pub fn main()")), "examples/readme.rs is out of date");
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
