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
fn readme_report_table_is_the_generated_one() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let report = std::fs::read_to_string(format!("{root}/docs/report/report.md")).unwrap();
    let begin = "<!-- begin: docs/report/report.md#grazing_checker -->\n";
    let start = readme.find(begin).unwrap() + begin.len();
    let copied = &readme[start..start + readme[start..].find("<!-- end -->").unwrap()];
    assert!(copied.lines().count() > 5, "table missing: run python3 tools/readme_tables.py");
    assert!(report.contains(copied), "README table differs from docs/report/report.md: run python3 tools/readme_tables.py");
}
