#!/usr/bin/env bash
# Builds and runs the README's library example as a user would: a new crate
# in a temporary folder OUTSIDE the repository, depending on texrast by
# path, run from that folder on a scene given by absolute path.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
dir="$(mktemp -d "${TMPDIR:-/tmp}/texrast-readme.XXXXXX")"
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
cat > "$dir/Cargo.toml" <<TOML
[package]
name = "floor"
version = "0.1.0"
edition = "2024"
publish = false

[dependencies]
texrast = { path = "$repo" }

[workspace]
TOML
# The README's first rust block, verbatim.
awk '/^```rust$/ {inside = 1; next} inside && /^```$/ {exit} inside {print}' "$repo/README.md" > "$dir/src/main.rs"
test -s "$dir/src/main.rs" || { echo "readme_crate: no rust block in README.md" >&2; exit 1; }
cp "$repo/Cargo.lock" "$dir/Cargo.lock"
# The build folder tools/dependent_isa.sh shares (same flags: both crates
# are outside the repository), so texrast compiles once for the two.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target/outside-crate}"
cd "$dir"
cargo run --quiet -- "$repo/assets/peers/floor_grid.json"
test -s "$dir/floor.png" || { echo "readme_crate: floor.png was not written" >&2; exit 1; }
# A missing texture is a readable message, not a Debug dump, and exit 1.
sed 's/grid300x200.png/nothere.png/' "$repo/assets/peers/floor_grid.json" > "$dir/broken.json"
if out="$(cargo run --quiet -- "$dir/broken.json" 2>&1)"; then
    echo "readme_crate: a missing texture did not fail" >&2; exit 1
fi
case "$out" in
    *"the scene's texture (field \`texture\`)"*nothere.png*) ;;
    *) echo "readme_crate: unclear error: $out" >&2; exit 1 ;;
esac
echo "readme_crate: the README example builds and runs outside the repository"
