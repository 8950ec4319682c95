#!/usr/bin/env python3
"""Copies generated tables into README.md between marker comments, so the
README never carries numbers typed by hand.

    python3 tools/readme_tables.py        (after the report command ran)

Markers: <!-- begin: docs/report/report.md#grazing_checker --> ... <!-- end -->
copies the first table under the heading `## grazing_checker` of that file.
"""
import re, sys, pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
MARK = re.compile(r"(<!-- begin: (\S+)#(\S+) -->\n)(.*?)(<!-- end -->)", re.S)


def table(path, heading):
    text = (ROOT / path).read_text()
    # The heading's first word is the marker's name (`## tunnel (...)` is
    # `#tunnel`).
    m = re.search(rf"^## {re.escape(heading)}(?: .*)?$", text, re.M)
    if not m:
        sys.exit(f"readme_tables: no heading '## {heading}' in {path}")
    lines, out = text[m.start():].splitlines()[1:], []
    for line in lines:
        if line.startswith("|"):
            out.append(line)
        elif out:
            break
    if not out:
        sys.exit(f"readme_tables: no table under '## {heading}' in {path}")
    return "\n".join(out) + "\n"


def main():
    readme = ROOT / "README.md"
    text = readme.read_text()
    new = MARK.sub(lambda m: m.group(1) + table(m.group(2), m.group(3)) + m.group(5), text)
    if new != text:
        readme.write_text(new)
        print("README.md updated")
    else:
        print("README.md already up to date")


if __name__ == "__main__":
    main()
