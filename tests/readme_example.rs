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
