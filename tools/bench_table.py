#!/usr/bin/env python3
"""Writes docs/perf.md from criterion's results, so no throughput number in
the README is typed by hand.

    cargo bench --bench sampler && cargo bench --bench raster && cargo bench --bench antialiasing \
        && cargo bench --bench bump
    python3 tools/bench_table.py [--criterion target/criterion] [--out docs/perf.md]
    python3 tools/bench_table.py --only aa|bump --out docs/perf_aa.md|docs/perf_bump.md
    python3 tools/readme_tables.py      (copies the tables into README.md)

Reads every `<bench>/new/benchmark.json` + `estimates.json` under the
criterion folder (the latest run of each benchmark) and reports the median.
Tables:
- `## sampler`: Msamples/s per filter (rows) and input (columns), for the
  f32 path (`Sampler::sample_batch`) and the RGBA8 fast path
  (`Sampler::sample_batch_rgba8`), one thread, 512x512 texture.
- `## mips`: mip-chain build time.
- `## raster`: ms per frame and Mpixels/s per scene, filter and thread count.
- `## anti-aliasing`: ms per frame per scene and method, 1 and 2 threads.
- `## bump mapping`: ms per frame, plain and bump-mapped, per scene, mode
  and instruction set, one thread.
The machine, the load average and the commit are written above the tables:
numbers are comparable only within one run on one machine.
"""
import argparse, datetime, json, os, pathlib, subprocess, sys

import machine

ROOT = pathlib.Path(__file__).resolve().parent.parent


def results(folder):
    out = {}
    for bj in folder.rglob("new/benchmark.json"):
        meta = json.loads(bj.read_text())
        est = json.loads((bj.parent / "estimates.json").read_text())
        elements = (meta.get("throughput") or {}).get("Elements")
        parts = [meta["group_id"]] + [p for p in (meta.get("function_id"), meta.get("value_str")) if p]
        out[tuple(parts)] = (est["median"]["point_estimate"], elements)
    return out


def commit():
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def sampler_table(res):
    found = {k[0].split("/", 1)[1] for k in res if k[0].startswith("sample/") and len(k) == 3}
    modes = [m for m in MODE_ORDER if m in found] + sorted(found - set(MODE_ORDER))
    inputs = ["magnified", "minified", "scanline"]
    cols = [(p, i) for p in ("f32", "rgba8") for i in inputs]
    lines = ["| filter | " + " | ".join(f"{p} {i}" for p, i in cols) + " |",
             "| --- | " + " | ".join("---:" for _ in cols) + " |"]
    for m in modes:
        cells = []
        for p, i in cols:
            r = res.get((f"sample/{m}", p, i))
            cells.append(f"{r[1] / r[0] * 1e3:.1f}" if r and r[1] else "")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return lines


def mips_table(res):
    lines = ["| level 0 | build ms | Mtexels/s |", "| --- | ---: | ---: |"]
    for k, (ns, el) in sorted(res.items()):
        if k[0] == "build_mips":
            lines.append(f"| {k[-1]} | {ns / 1e6:.2f} | {el / ns * 1e3:.0f} |")
    return lines


def raster_table(res):
    lines = ["| scene | filter | threads | ms / frame | Mpixels/s |", "| --- | --- | ---: | ---: | ---: |"]
    rows = [(k, v) for k, v in res.items() if k[0].startswith("render/") and len(k) == 3]
    order = lambda kv: (kv[0][0], MODE_ORDER.index(kv[0][1]) if kv[0][1] in MODE_ORDER else 99, kv[0][2])
    for (g, mode, threads), (ns, el) in sorted(rows, key=order):
        lines.append(f"| {g.split('/', 1)[1]} | {mode} | {threads.rstrip('t')} | {ns / 1e6:.2f} | {el / ns * 1e3:.1f} |")
    return lines


def paths_table(res):
    lines = ["| scene | instruction set | point ms | trilinear ms | aniso16 ms | aniso16 / trilinear |",
             "| --- | --- | ---: | ---: | ---: | ---: |"]
    groups = sorted({k[0] for k in res if k[0].startswith("paths/") and len(k) == 3})
    for g in groups:
        for isa in ISA_ORDER:
            pt, tri, ani = (res.get((g, m, isa)) for m in ("point", "trilinear", "aniso16"))
            if tri and ani and pt:
                lines.append(f"| {g.split('/', 1)[1]} | {isa} | {pt[0] / 1e6:.2f} | {tri[0] / 1e6:.2f} | "
                             f"{ani[0] / 1e6:.2f} | {ani[0] / tri[0]:.1f}x |")
    return lines


AA_ORDER = ["none", "ssaa2x2", "ssaa4x4", "rgss4", "ssaa:1.5", "msaa4", "msaa8", "msaa16", "mask16",
            "accum:1", "accum:8", "edge"]


def aa_table(res):
    lines = ["| scene | aa | 1 thread ms | 2 threads ms | / none (1 thread) |", "| --- | --- | ---: | ---: | ---: |"]
    groups = sorted({k[0] for k in res if k[0].startswith("aa/") and len(k) == 3})
    for g in groups:
        none = res.get((g, "none", "1t"))
        for aa in AA_ORDER:
            one, two = res.get((g, aa, "1t")), res.get((g, aa, "2t"))
            if not one or not two or not none:
                continue
            lines.append(f"| {g.split('/', 1)[1]} | {aa} | {one[0] / 1e6:.2f} | {two[0] / 1e6:.2f} | "
                         f"{one[0] / none[0]:.1f}x |")
    return lines


def aa_section(res):
    return [
        "`benches/antialiasing.rs`: trilinear with every `--aa` method against `none`, 1024x768, the edge "
        "scene (`scenes::edge_scene`) and the tunnel (edges in every tile). Each method's error against the "
        "truth is in [report/report.md](report/report.md) (scenes `edges` and `edges_coverage`).",
        "",
        *aa_table(res),
        "",
    ]


ISA_ORDER = ["portable", "sse4.1", "avx2", "avx512", "avx512vnni"]


def bump_table(res):
    lines = ["| scene | mode | instruction set | plain ms | bump ms | bump / plain |",
             "| --- | --- | --- | ---: | ---: | ---: |"]
    groups = sorted({k[0] for k in res if k[0].startswith("bump/") and len(k) == 3})
    for g in groups:
        names = {k[1] for k in res if k[0] == g}
        for mode in MODE_ORDER:
            bumped = [n for n in names if n.startswith(f"{mode}/") and not n.endswith("/plain")]
            for isa in ISA_ORDER:
                plain = res.get((g, f"{mode}/plain", isa))
                for n in bumped:
                    b = res.get((g, n, isa))
                    if plain and b:
                        lines.append(f"| {g.split('/', 1)[1]} ({n.split('/', 1)[1]}) | {mode} | {isa} | "
                                     f"{plain[0] / 1e6:.2f} | {b[0] / 1e6:.2f} | {b[0] / plain[0]:.1f}x |")
    return lines


def bump_section(res):
    return [
        "`benches/bump.rs`: the report's emboss floor and EMBM plane at 320x240 (the scenes docs/peers.md "
        "compares with llvmpipe), each with and without its bump stage, one thread, with each instruction "
        "set this CPU has forced.",
        "",
        *bump_table(res),
        "",
    ]


# --only NAME: the title, the bench and the section of a file of one table.
ONLY = {
    "aa": ("Anti-aliasing frame times", "antialiasing", aa_section),
    "bump": ("Bump-mapped frame times", "bump", bump_section),
}


MODE_ORDER = ["point", "bilinear", "mip_point", "mip_bilinear", "mip_linear", "trilinear",
              "aniso2", "aniso4", "aniso8", "aniso16", "ewa"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--criterion", default=str(ROOT / "target" / "criterion"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "perf.md"))
    ap.add_argument("--only", choices=sorted(ONLY),
                    help="write only that table (after its bench alone: cargo bench --bench antialiasing or bump)")
    a = ap.parse_args()
    folder = pathlib.Path(a.criterion)
    if not folder.is_dir():
        sys.exit(f"bench_table: no criterion results in {folder} (run cargo bench first)")
    res = results(folder)
    if not res:
        sys.exit(f"bench_table: {folder} holds no finished benchmarks")
    load = os.getloadavg()
    stamp = (f"- Written {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')}, "
             f"texrast {commit()}, {os.cpu_count()} cores ({machine.describe()}); load average when written "
             f"{load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}.")
    if a.only:
        title, bench, section = ONLY[a.only]
        text = [
            f"# {title}",
            "",
            f"Written by `python3 tools/bench_table.py --only {a.only} --out {os.path.relpath(a.out, ROOT)}` from the latest "
            f"`cargo bench --bench {bench}`; do not edit by hand.",
            "",
            stamp,
            "- Medians of criterion's samples. Compare rows within one run only.",
            "",
            *section(res),
        ]
        pathlib.Path(a.out).write_text("\n".join(text))
        return
    text = [
        "# Measured throughput",
        "",
        "Written by `python3 tools/bench_table.py` from the latest `cargo bench` results; do not edit by hand.",
        "",
        stamp,
        "- Medians of criterion's samples. Compare rows within one run only.",
        "",
        "## sampler",
        "",
        "Msamples/s, one thread, 512x512 RGBA8 noise texture with its mip chain, 64K samples per batch. "
        "`f32`: `Sampler::sample_batch` (linear f32 out); `rgba8`: `Sampler::sample_batch_rgba8` "
        "(the renderer's fixed-point path, sixteen-wide with AVX-512, eight-wide with AVX2 or four-wide with SSE4.1, whichever the CPU has). `magnified` / `minified`: random uvs at 0.5 / 4 "
        "texels per pixel; `scanline`: rows of 64 samples stepping 4 texels per pixel, as a rasterized span.",
        "",
        *sampler_table(res),
        "",
        "## mips",
        "",
        *mips_table(res),
        "",
        "## raster",
        "",
        "Whole frames (clear + draw) of the bench's procedural scenes, 256x256 grid texture.",
        "",
        *raster_table(res),
        "",
        "## vector paths",
        "",
        "The grazing plane and the floor at one thread with the instruction set forced "
        "(`RenderOptions::isa`): `portable` scalar fixed point, `sse4.1` four lanes, `avx2` eight, `avx512` "
        "sixteen without VNNI, `avx512vnni` with it; sets this CPU lacks are left out (the bench names them as "
        "skipped). Every set runs the same generic kernels (src/simd's `Vector` at its width): the mip "
        "filters in groups of its width, aniso's probes one lane per pixel or in packed slots.",
        "",
        *paths_table(res),
        "",
        "Each set against Mesa llvmpipe in one run (point, bilinear, trilinear; 1 and 2 threads): "
        "[peers_isa.md](peers_isa.md), written by `python3 tools/compare_peers.py --isa sse4.1,avx2,avx512vnni "
        "--out docs/peers_isa.md --work-dir target/peers_isa` (leave out the sets the machine lacks; "
        "its header names the CPU it ran on).",
        "",
        "## anti-aliasing",
        "",
        *aa_section(res),
        "## bump mapping",
        "",
        *bump_section(res),
    ]
    pathlib.Path(a.out).write_text("\n".join(text))
    print(f"wrote {a.out} ({len(res)} benchmarks)")


if __name__ == "__main__":
    main()
