"""One line naming this machine's CPU for the measurement files: the model,
its family and model numbers (AMD names every EPYC alike, so the family
tells Zen 3 from Zen 5) and the widest vector set whose features the CPU
lists, read from /proc/cpuinfo with the features each token of
src/simd/x86.rs requires (docs name each figure's set). The renderer does
not print the set it ran on; `cargo run --release --example isa` does."""
import platform


def describe():
    fields, flags = {}, set()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if not line.strip():
                    break  # the first processor is enough
                key, _, value = line.partition(":")
                fields[key.strip()] = value.strip()
        flags = set(fields.get("flags", "").split())
    except OSError:
        pass
    model = fields.get("model name") or platform.processor() or "unknown CPU"
    if "cpu family" in fields and "model" in fields:
        model += f", family {fields['cpu family']} model {fields['model']}"
    # The Avx2 token's features (lzcnt is listed as abm).
    avx2 = {"sse4_1", "avx2", "fma", "bmi1", "bmi2", "abm"} <= flags
    if avx2 and {"avx512f", "avx512bw"} <= flags:
        isa = "AVX-512" + (" with VNNI" if "avx512_vnni" in flags else "")
    elif avx2:
        isa = "AVX2, no AVX-512"
    elif "sse4_1" in flags:
        isa = "SSE4.1, no AVX2"
    else:
        isa = None
    return model + (f", {isa}" if isa else "")


if __name__ == "__main__":
    print(describe())
