#!/usr/bin/env python3
"""Compare texrast with Mesa llvmpipe in ONE run and write docs/peers.md.

    cargo build --release --example render
    python3 tools/compare_peers.py [SCENE.json ...] [--threads 1,2] [--frames 150]

For every scene and thread count this runs llvmpipe once (through
../shared/peers/render.py, all modes in one process, PNGs written) and our
`target/release/examples/render` once per mode (point, bilinear, trilinear,
and trilinear with `--lod-granularity quad`, and msaa4; scenes with `bump`:
point, bilinear, trilinear and aniso16), then compares the images:

- point, bilinear: % of pixels within 2/255 of llvmpipe on every channel
  (SCENES.md asks for >= 99%);
- trilinear --lod-granularity quad vs llvmpipe trilinear: % within 8/255
  (>= 97% asked, power-of-two textures only; llvmpipe builds NPOT mip
  levels its own way, so NPOT trilinear is judged against the truth).

Times are the medians both tools print; ratio = ours / llvmpipe (< 1: we
are faster). The load from other processes is recorded for every
measurement (render.py's `other_cpu_load` for llvmpipe; the same /proc/stat
count minus the child's own CPU time for ours) together with the load
average, because the numbers are only comparable within one run.

The shared folder (peers/render.py) is looked up next to the repository
(`<repo>/../shared`), or next to the main checkout when this is a git
worktree, or at $TEXRAST_SHARED. The peer virtualenv is `<repo>/.venv-peers`
(see ../shared/peers/README.md for its one-time set-up).
"""
import argparse, datetime, json, math, os, subprocess, sys, time

import machine

DEFAULT_SCENES = ["assets/scenes/plane_grazing.json", "assets/scenes/tunnel.json",
                  "assets/peers/floor_grid.json", "assets/scenes/edges.json", "assets/scenes/fan.json",
                  "assets/scenes/bump_emboss.json", "assets/scenes/bump_embm.json"]
# (row label, our --mode, extra args, llvmpipe mode to compare with, tolerance /255, required %)
ROWS = [
    ("point", "point", [], "point", 2, 99.0),
    ("bilinear", "bilinear", [], "bilinear", 2, 99.0),
    ("trilinear", "trilinear", [], "trilinear", 8, None),  # default (pixel) LOD: timing; image not judged
    ("trilinear, quad LOD", "trilinear", ["--lod-granularity", "quad"], "trilinear", 8, 97.0),
    # llvmpipe's MSAA is at most 4x; the images differ by design (its sample positions), so timing only.
    ("trilinear, msaa4", "trilinear", ["--aa", "msaa4"], "trilinear_msaa4", 8, None),
]
# Scenes with `bump` (llvmpipe runs SCENES.md's formulas as GLSL shaders): every row is timed; the
# images are judged by RMSE against the truth (tools/peer_truth.py), so agreement is informative.
BUMP_ROWS = [
    ("point", "point", [], "point", 2, None),
    ("bilinear", "bilinear", [], "bilinear", 2, None),
    ("trilinear", "trilinear", [], "trilinear", 8, None),
    ("aniso16", "aniso16", [], "aniso16", 8, None),
]


def peer_modes(rows):
    return list(dict.fromkeys(r[3] for r in rows))


def fail(msg):
    sys.exit(f"compare_peers: {msg}")


def git(repo, *args):
    try:
        return subprocess.run(["git", "-C", repo, *args], capture_output=True, text=True,
                              check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def find_repo():
    here = os.path.dirname(os.path.abspath(__file__))
    top = git(here, "rev-parse", "--show-toplevel")
    return top or os.path.dirname(here)


def find_shared(repo):
    cands = []
    if os.environ.get("TEXRAST_SHARED"):
        cands.append(os.environ["TEXRAST_SHARED"])
    cands.append(os.path.join(repo, "..", "shared"))
    common = git(repo, "rev-parse", "--path-format=absolute", "--git-common-dir")
    if common:  # a worktree: the main checkout's .git; shared/ sits next to that checkout
        cands.append(os.path.join(os.path.dirname(common), "..", "shared"))
    for c in cands:
        if os.path.isfile(os.path.join(c, "peers", "render.py")):
            return os.path.abspath(c)
    return None


def cpu_snapshot():
    """(wall s, busy CPU s of the machine, CPU s of our finished children) as render.py counts."""
    tick = os.sysconf("SC_CLK_TCK")
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    busy = sum(v[:8]) - v[3] - v[4]
    t = os.times()
    return time.perf_counter(), busy / tick, t.children_user + t.children_system + t.user + t.system


def other_load(a, b):
    wall = b[0] - a[0]
    return max(0.0, ((b[1] - a[1]) - (b[2] - a[2])) / wall) if wall > 0 else 0.0


def loadavg():
    try:
        with open("/proc/loadavg") as f:
            return [float(x) for x in f.read().split()[:3]]
    except OSError:
        return None


def run_ours(binary, scene, mode, extra, threads, frames, out):
    cmd = [binary, scene, "--mode", mode, "--out", out, "--threads", str(threads),
           "--frames", str(frames), *extra]
    a = cpu_snapshot()
    p = subprocess.run(cmd, capture_output=True, text=True)
    b = cpu_snapshot()
    if p.returncode != 0:
        fail(f"our renderer failed ({' '.join(cmd)}): {p.stderr.strip()}")
    lines = [l for l in p.stdout.strip().splitlines() if l.strip()]
    try:
        r = json.loads(lines[-1])
    except (IndexError, json.JSONDecodeError):
        fail(f"our renderer printed no JSON last line ({' '.join(cmd)})")
    r["other_cpu_load"] = other_load(a, b)
    return r


def run_llvmpipe(py, render_py, scene, threads, out_dir, modes):
    cmd = [py, render_py, scene, "--driver", "llvmpipe", "--threads", str(threads),
           "--modes", ",".join(modes), "--out-dir", out_dir]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"render.py failed ({' '.join(cmd)}):\n{p.stderr.strip()}")
    try:
        return json.loads(p.stdout.strip().splitlines()[-1])
    except (IndexError, json.JSONDecodeError):
        fail(f"render.py printed no JSON ({' '.join(cmd)})")


def agreement(ours_png, peer_png, tol):
    """% of pixels whose every RGBA channel is within tol/255, and the max difference."""
    import numpy as np
    from PIL import Image
    a = np.asarray(Image.open(ours_png).convert("RGBA"), dtype=np.int16)
    b = np.asarray(Image.open(peer_png).convert("RGBA"), dtype=np.int16)
    if a.shape != b.shape:
        return None, None, None
    d = np.abs(a - b).max(axis=2)
    return 100.0 * float((d <= tol).mean()), int(d.max()), int((d > tol).sum())


def same_bits(p, q):
    with open(p, "rb") as f, open(q, "rb") as g:
        return f.read() == g.read()


def image_bits(png):
    import numpy as np
    from PIL import Image
    return np.asarray(Image.open(png).convert("RGBA")).tobytes()


def is_pot(n):
    return n > 0 and n & (n - 1) == 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", default=DEFAULT_SCENES)
    ap.add_argument("--threads", default="1,2", help="comma-separated thread counts (default 1,2)")
    ap.add_argument("--frames", type=int, default=150,
                    help="our timed frames per run (default 150; the peer times ~1.5 s per mode)")
    ap.add_argument("--out", default="docs/peers.md", help="markdown report (default docs/peers.md)")
    ap.add_argument("--work-dir", default="target/peers", help="PNGs and raw JSON (default target/peers)")
    ap.add_argument("--isa", default="auto",
                    help="comma-separated instruction sets for our rows (render --isa; default auto), e.g. "
                         "sse4.1,avx2 for one table per set against llvmpipe in the same run")
    a = ap.parse_args()
    isas = a.isa.split(",")

    def per_isa(table):
        return [(label if isa == "auto" else f"{label} [{isa}]", mode, extra + ([] if isa == "auto" else ["--isa", isa]),
                 pmode, tol, need) for isa in isas for label, mode, extra, pmode, tol, need in table]

    repo = find_repo()
    shared = find_shared(repo)
    venv_py = os.path.join(repo, ".venv-peers", "bin", "python")
    if shared is None:
        fail(f"no shared/peers/render.py found next to the repository ({os.path.abspath(os.path.join(repo, '..', 'shared'))}); "
             "check out the repo next to the shared/ folder or set TEXRAST_SHARED")
    if not os.access(venv_py, os.X_OK):
        fail(f"peer virtualenv missing: {venv_py} (set-up in {shared}/peers/README.md: "
             "python3 -m venv .venv-peers && .venv-peers/bin/pip install moderngl numpy pillow)")
    # numpy/pillow come from the venv: re-run under it if this interpreter lacks them.
    try:
        import numpy, PIL  # noqa: F401
    except ImportError:
        if os.environ.get("COMPARE_PEERS_REEXEC"):
            fail(f"numpy/pillow missing in {venv_py}")
        os.environ["COMPARE_PEERS_REEXEC"] = "1"
        os.execv(venv_py, [venv_py, os.path.abspath(__file__), *sys.argv[1:]])
    binary = os.path.join(repo, "target", "release", "examples", "render")
    if not os.access(binary, os.X_OK):
        fail(f"{binary} missing: run `cargo build --release --example render` first")
    render_py = os.path.join(shared, "peers", "render.py")
    threads = [int(t) for t in a.threads.split(",")]
    os.chdir(repo)
    work = os.path.abspath(a.work_dir)
    os.makedirs(work, exist_ok=True)

    load_start, t_start = loadavg(), datetime.datetime.now(datetime.timezone.utc)
    report = {"scenes": []}
    for scene in a.scenes:
        if not os.path.isfile(scene):
            fail(f"scene file not found: {scene}")
        with open(scene) as f:
            sc = json.load(f)
        name = sc["name"]
        entry = {"scene": scene, "name": name, "width": sc["width"], "height": sc["height"],
                 "triangles": len(sc["triangles"]), "bump": (sc.get("bump") or {}).get("method"), "runs": []}
        rows = per_isa(BUMP_ROWS if entry["bump"] else ROWS)
        for t in threads:
            peer_dir = os.path.join(work, f"llvmpipe_t{t}")
            print(f"[{name}] llvmpipe, {t} thread(s) ...", file=sys.stderr, flush=True)
            peer = run_llvmpipe(venv_py, render_py, scene, t, peer_dir, peer_modes(rows))
            entry.setdefault("texture_size", peer.get("texture_size"))
            entry.setdefault("mesa", peer["info"]["GL_VERSION"] + " / " + peer["info"]["GL_RENDERER"])
            pres = {r["mode"]: r for r in peer["results"]}
            for label, mode, extra, pmode, tol, need in rows:
                isa = extra[extra.index("--isa") + 1] if "--isa" in extra else None
                tag = (mode + ("_quad" if "--lod-granularity" in extra else "")
                       + (f"_{extra[extra.index('--aa') + 1]}" if "--aa" in extra else "") + (f"_{isa}" if isa else ""))
                out = os.path.join(work, f"ours_t{t}", f"{name}__{tag}.png")
                os.makedirs(os.path.dirname(out), exist_ok=True)
                print(f"[{name}] ours {label}, {t} thread(s) ...", file=sys.stderr, flush=True)
                ours = run_ours(binary, scene, mode, extra, t, a.frames, out)
                pr = pres[pmode]
                agree, maxd, n_off = agreement(out, os.path.join(peer_dir, f"{name}__{pmode}.png"), tol)
                entry["runs"].append({
                    "label": label, "tag": tag, "threads": t, "threads_used": ours.get("threads"),
                    "ours_ms": ours["median_ms"], "ours_min_ms": ours["min_ms"], "ours_frames": ours["frames"],
                    "ours_other_load": ours["other_cpu_load"], "peer_ms": pr["median_ms"],
                    "peer_min_ms": pr["min_ms"], "peer_frames": pr["frames"],
                    "peer_other_load": pr.get("other_cpu_load"), "tol": tol, "need": need,
                    "agree_pct": agree, "max_diff": maxd, "pixels_off": n_off, "png": out,
                    "peer_png": os.path.join(peer_dir, f"{name}__{pmode}.png")})
        report["scenes"].append(entry)
    load_end, t_end = loadavg(), datetime.datetime.now(datetime.timezone.utc)
    report.update(loadavg_start=load_start, loadavg_end=load_end, start=t_start.isoformat(),
                  end=t_end.isoformat())
    with open(os.path.join(work, "peers.json"), "w") as f:
        json.dump(report, f, indent=1)
    write_markdown(a, repo, report, threads)
    print(f"wrote {a.out} (raw data: {os.path.relpath(os.path.join(work, 'peers.json'), repo)})", file=sys.stderr)


def fmt_load(x):
    return "?" if x is None else f"{x:.2f}"


def write_markdown(a, repo, report, threads):
    cpu = machine.describe()
    commit = git(repo, "rev-parse", "--short", "HEAD") or "?"
    dirty = " (with uncommitted changes)" if git(repo, "status", "--porcelain", "--untracked-files=no") else ""
    la0, la1 = report["loadavg_start"], report["loadavg_end"]
    all_loads = [r[k] for s in report["scenes"] for r in s["runs"]
                 for k in ("ours_other_load", "peer_other_load") if r[k] is not None]
    L = []
    L.append("# texrast vs Mesa llvmpipe\n")
    L.append("Written by `python3 tools/compare_peers.py` (after `cargo build --release --example render`);"
             " do not edit by hand. Every number below comes from that one run.\n")
    L.append(f"- Run: {report['start'][:19]}Z to {report['end'][:19]}Z, texrast {commit}{dirty}, "
             f"{os.cpu_count()} cores ({cpu}), {report['scenes'][0].get('mesa', '?') if report['scenes'] else '?'}.")
    L.append(f"- Machine load: load average {' / '.join(fmt_load(x) for x in la0 or [None])} (1/5/15 min) "
             f"at the start, {' / '.join(fmt_load(x) for x in la1 or [None])} at the end; CPU used by other "
             f"processes during the measurements: {min(all_loads):.2f} to {max(all_loads):.2f} cores "
             f"(of {os.cpu_count()})." if all_loads else "- Machine load: not measured.")
    busy = la0 and la0[0] > 0.5 * (os.cpu_count() or 1)
    if busy:
        L.append(f"- **The machine was loaded by other work during this run** (load {la0[0]:.1f} on "
                 f"{os.cpu_count()} cores): absolute times are inflated and noisy, 2-thread times most of all; "
                 "compare ours with llvmpipe only within a row, and re-run on an idle machine for real figures.")
    L.append(f"- Ours: `target/release/examples/render SCENE --mode M --threads T --frames {a.frames}` "
             "(median of the timed frames after one warm-up). llvmpipe: `render.py --driver llvmpipe "
             "--threads T` (median of >= 10 frames, ~1.5 s per mode). Frame = clear + draw, no file I/O "
             "or mip building.")
    L.append("- ratio = ours / llvmpipe (below 1: we are faster). load = cores used by other processes "
             "while that measurement ran (ours / llvmpipe).")
    L.append("- agreement = % of pixels within tol/255 of llvmpipe's image (same thread count) on every "
             "channel (rounded down; n off = pixels outside tol); max = largest channel difference. Required (SCENES.md): point and bilinear >= 99% "
             "within 2/255; trilinear with `--lod-granularity quad` >= 97% within 8/255 on power-of-two "
             "textures. Our default (per-pixel) trilinear is timed as the speed criterion uses default "
             "options; its agreement is informative only, as is msaa4's (llvmpipe's sample positions are "
             "its own). Bump-mapped scenes are judged by RMSE against the truth (docs/peer_truth, "
             "`tools/peer_truth.py`); here they are timed, agreement informative.\n")
    for s in report["scenes"]:
        tw, th = (s.get("texture_size") or [0, 0])
        pot = is_pot(tw) and is_pot(th)
        L.append(f"## {s['name']} (`{s['scene']}`)\n")
        bump = f", bump mapping: {s['bump']}" if s.get("bump") else ""
        L.append(f"{s['width']}x{s['height']}, {s['triangles']} triangles, texture {tw}x{th}{bump}"
                 f"{'' if pot else ' (NPOT: trilinear is judged against the truth, not llvmpipe)'}.\n")
        L.append("| mode | threads | ours ms | llvmpipe ms | ratio | agreement | tol | max | required | load (ours / llvmpipe) |")
        L.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | --- |")
        for r in s["runs"]:
            need = r["need"]
            if need is None or (r["tol"] == 8 and not pot):
                req = "not judged"
            else:
                ok = r["agree_pct"] is not None and r["agree_pct"] >= need
                req = f">= {need:g}%: {'pass' if ok else '**FAIL**'}"
            # Rounded down, so that 100% means every pixel is within tolerance.
            agree = ("size differs" if r["agree_pct"] is None else
                     f"{math.floor(r['agree_pct'] * 1000) / 1000:.3f}% ({r['pixels_off']} off)")
            thr = str(r["threads"]) + ("" if r["threads_used"] in (None, r["threads"]) else f" (used {r['threads_used']})")
            L.append(f"| {r['label']} | {thr} | {r['ours_ms']:.2f} | {r['peer_ms']:.2f} | "
                     f"{r['ours_ms'] / r['peer_ms']:.2f} | {agree} | {r['tol']} | {r['max_diff']} | {req} | "
                     f"{fmt_load(r['ours_other_load'])} / {fmt_load(r['peer_other_load'])} |")
        # Determinism across thread counts (SCENES.md: 1 and 2 threads give the same image bit for bit).
        notes = []
        if len(threads) > 1:
            for tag in dict.fromkeys(r["tag"] for r in s["runs"]):
                pngs = [r["png"] for r in s["runs"] if r["tag"] == tag]
                ok = all(image_bits(p) == image_bits(pngs[0]) for p in pngs[1:])
                notes.append(f"{tag} {'identical' if ok else '**DIFFER**'}")
        if notes:
            L.append(f"\nOur images at threads {', '.join(map(str, threads))}: " + "; ".join(notes) + ".")
            pn = []
            for tag in dict.fromkeys(r["tag"] for r in s["runs"] if not r["tag"].endswith("_quad")):
                pngs = [r["peer_png"] for r in s["runs"] if r["tag"] == tag]
                ok = all(image_bits(p) == image_bits(pngs[0]) for p in pngs[1:])
                pn.append(f"{tag} {'identical' if ok else '**DIFFER**'}")
            L.append(f"llvmpipe's images at threads {', '.join(map(str, threads))}: " + "; ".join(pn) + ".")
        L.append("")
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        f.write("\n".join(L).rstrip() + "\n")


if __name__ == "__main__":
    main()
