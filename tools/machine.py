"""One line naming this machine's CPU for the measurement files: the model,
its family and model numbers (AMD names every EPYC alike, so the family
tells Zen 3 from Zen 5) and the widest vector instruction set texrast's
run-time detection can pick on it (docs name each figure's set)."""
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
    if {"avx512f", "avx512bw"} <= flags:
        isa = "AVX-512" + (" with VNNI" if "avx512_vnni" in flags else "")
    elif "avx2" in flags:
        isa = "AVX2, no AVX-512"
    elif "sse4_1" in flags:
        isa = "SSE4.1, no AVX2"
    else:
        isa = None
    return model + (f", {isa}" if isa else "")


if __name__ == "__main__":
    print(describe())
