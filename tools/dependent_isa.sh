#!/usr/bin/env bash
# A crate that depends on texrast by path, built with default flags (no
# target CPU, none of this repository's .cargo/config.toml), must take the
# same vector path as the repository's own build: both print what
# examples/isa.rs prints, and the lines must be equal.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
dir="$(mktemp -d "${TMPDIR:-/tmp}/texrast-dependent.XXXXXX")"
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/src"
cat > "$dir/Cargo.toml" <<TOML
[package]
name = "dependent"
version = "0.1.0"
edition = "2024"
publish = false

[dependencies]
texrast = { path = "$repo" }
glam = "0.34"

[workspace]
TOML
cp "$repo/examples/isa.rs" "$dir/src/main.rs"
cp "$repo/Cargo.lock" "$dir/Cargo.lock"
# Outside the repository, so its .cargo/config.toml does not apply; the
# build folder is tools/readme_crate.sh's (the same flags), so texrast
# compiles once for both, and never with the repository's flags.
export CARGO_TARGET_DIR="$repo/target/outside-crate"
theirs="$(cd "$dir" && env -u RUSTFLAGS cargo run --quiet)"
unset CARGO_TARGET_DIR
# The test profile: CI's `cargo test` has built the example already.
ours="$(cd "$repo" && cargo run --quiet --profile test --example isa)"
echo "dependent crate: $theirs"
echo "this repository: $ours"
[ "$theirs" = "$ours" ] || { echo "dependent_isa: the paths differ" >&2; exit 1; }
case "$ours" in
    *"ran portable"*) grep -qw sse4_1 /proc/cpuinfo && { echo "dependent_isa: portable on an SSE4.1 CPU" >&2; exit 1; } ;;
esac
echo "dependent_isa: a dependent crate runs the same vector path"
