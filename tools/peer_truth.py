#!/usr/bin/env python3
"""Score Mesa's images against the same truth as ours and write docs/peer_truth/.

    cargo build --release --example report
    python3 tools/peer_truth.py [SCENE.json ...] [--edge-scenes SCENE.json ...]
                                [--out docs/peer_truth] [--frames 3]

SCENES.md judges every mode by its RMSE against the truth: at most 1.1x
llvmpipe's for point, bilinear, the mip modes and trilinear, softpipe's
anisoN for anisoN and softpipe's aniso16 (an EWA) for ewa. This renders
each scene with both drivers through ../shared/peers/render.py (llvmpipe:
the non-anisotropic modes, whose anisotropic path ignores the limit and
takes minutes; softpipe: aniso2..16; a scene with `bump`, judged against
llvmpipe in every mode, gets every mode from llvmpipe; an edge scene
("Anti-aliasing": our msaa4 against llvmpipe's trilinear_msaa4) gets
trilinear and trilinear_msaa4 from llvmpipe), PNGs into
target/peers/<driver>/, then
runs our report over the same scenes with `--peer` for each driver, so
report.md gains an "Against the peers" section computed from the images.

The shared folder and the peer virtualenv are found as in
tools/compare_peers.py.
"""
import argparse, json, os, subprocess, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_peers import find_repo, find_shared  # noqa: E402


def fail(msg):
    sys.exit(f"peer_truth: {msg}")

DEFAULT_SCENES = ["assets/scenes/plane_grazing.json", "assets/scenes/tunnel.json",
                  "assets/peers/floor_grid.json", "assets/scenes/mirror_npot.json",
                  "assets/scenes/bump_emboss.json", "assets/scenes/bump_embm.json"]
DEFAULT_EDGE_SCENES = ["assets/scenes/edges.json", "assets/scenes/fan.json"]
EDGE_MODES = {"llvmpipe": "trilinear,trilinear_msaa4"}
DRIVER_MODES = {
    "llvmpipe": "point,bilinear,mip_point,mip_bilinear,mip_linear,trilinear",
    "softpipe": "aniso2,aniso4,aniso8,aniso16",
}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", default=DEFAULT_SCENES)
    ap.add_argument("--edge-scenes", nargs="*", default=DEFAULT_EDGE_SCENES,
                    help="scenes rendered with every anti-aliasing method (the report's --edge-scenes)")
    ap.add_argument("--out", default="docs/peer_truth", help="report folder, relative to the repository")
    ap.add_argument("--frames", type=int, default=3, help="our timed frames per configuration")
    a = ap.parse_args()
    repo = find_repo()
    shared = find_shared(repo)
    py = os.path.join(repo, ".venv-peers", "bin", "python")
    if not os.path.exists(py):
        fail(f"{py} missing; see {shared}/peers/README.md for the one-time set-up")
    report = os.path.join(repo, "target", "release", "examples", "report")
    if not os.path.exists(report):
        fail(f"{report} missing; run `cargo build --release --example report` first")
    # Paths relative to the repository, so the report names no machine's folders.
    scenes = [os.path.relpath(os.path.abspath(s), repo) for s in a.scenes]
    edge_scenes = [os.path.relpath(os.path.abspath(s), repo) for s in a.edge_scenes]
    for s in scenes + edge_scenes:
        if not os.path.exists(os.path.join(repo, s)):
            fail(f"{s}: no such scene file")
    peer_args = []
    for driver, modes in DRIVER_MODES.items():
        out = os.path.join("target", "peers", driver)
        os.makedirs(os.path.join(repo, out), exist_ok=True)
        for s in scenes + edge_scenes:
            with open(os.path.join(repo, s)) as f:
                bump = "bump" in json.load(f)
            # Bump scenes are judged against llvmpipe in every mode (SCENES.md).
            scene_modes = modes
            if s in edge_scenes:
                scene_modes = EDGE_MODES.get(driver, "")
            elif bump:
                scene_modes = ",".join(DRIVER_MODES.values()) if driver == "llvmpipe" else ""
            if not scene_modes:
                continue
            print(f"peer_truth: {driver} {os.path.basename(s)}", file=sys.stderr)
            r = subprocess.run([py, os.path.join(shared, "peers", "render.py"), s, "--driver", driver,
                                "--threads", "1", "--modes", scene_modes, "--out-dir", out, "--min-frames", "1",
                                "--warmup", "1", "--budget-s", "0.2", "--clear-frames", "0"],
                               stdout=subprocess.DEVNULL, cwd=repo)
            if r.returncode != 0:
                fail(f"render.py {driver} {s} failed ({r.returncode})")
        peer_args += ["--peer", f"{driver}={out}"]
    r = subprocess.run([report, "--out", a.out, "--frames", str(a.frames), "--no-images",
                        "--scenes", *scenes, *(["--edge-scenes", *edge_scenes] if edge_scenes else []),
                        *peer_args], cwd=repo)
    if r.returncode != 0:
        fail(f"report failed ({r.returncode})")


if __name__ == "__main__":
    main()
