#!/usr/bin/python3
"""The headline results table (dev split beside CGAL and people) from the generated dev tables.

Reads experiments/results/psb_dev.md (written by experiments/psb_dev.sh) and reference_methods.tsv,
and writes the table between the `results:begin` / `results:end` markers of README.md and
docs/results.md. `--check` writes nothing and exits 1 if either file's table is stale.
"""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
RESULTS = ROOT / "experiments" / "results"
TARGETS = [ROOT / "README.md", ROOT / "docs" / "results.md"]
BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"


def dev_rows():
    text = (RESULTS / "psb_dev.md").read_text()
    stamp = re.search(r"from commit (\S+).* on (\d{4}-\d\d-\d\d)", text.splitlines()[0])
    lines = text.splitlines()
    header = next(i for i, l in enumerate(lines) if l.startswith("| set |"))
    cols = [c.strip() for c in lines[header].strip("|").split("|")]
    rows = {}
    for line in lines[header + 2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = dict(zip(cols, cells))
    return rows, stamp.group(1), stamp.group(2)


def reference_rows():
    rows = []
    for line in (RESULTS / "reference_methods.tsv").read_text().splitlines():
        if line.startswith("#") or line.startswith("method\t"):
            continue
        m, cd, ham, gce, lce, ri, parts = line.split("\t")
        rows.append((m, cd, ham, gce, lce, ri, parts))
    return rows


def table():
    rows, commit, date = dev_rows()
    out = ["| PSB dev split, 76 models (lower is better) | 1 − RI | CD | Hamming | GCE | LCE | parts |",
           "|---|---|---|---|---|---|---|"]
    names = {"all": "skelseg, defaults", "by model: the humans' part count": "skelseg, the humans' part count per model",
             "the short-cut paper's method (configs/paper.toml)": "the short-cut paper's method, as published"}
    for key, name in names.items():
        if key not in rows:
            continue
        r = rows[key]
        out.append(f"| {name} | {r['1 − RI']} | {r['CD']} | {r['Hamming']} | {r['GCE']} | {r['LCE']} | {r['parts']} |")
    for m, cd, ham, gce, lce, ri, parts in reference_rows():
        out.append(f"| {m} | {ri} | {cd} | {ham} | {gce} | {lce} | {parts} |")
    out.append("")
    out.append(f"skelseg's rows: `experiments/results/psb_dev.md`, generated at {commit} on {date}; "
               "the others: `experiments/results/reference_methods.tsv`.")
    return "\n".join(out)


def categories():
    """The per-category table of psb_dev.md beside CGAL's and people's 1 − RI per category."""
    text = (RESULTS / "psb_dev.md").read_text().splitlines()
    header = next(i for i, l in enumerate(text) if l.startswith("| category |"))
    cols = [c.strip() for c in text[header].strip("|").split("|")]
    ref = {}
    for line in (RESULTS / "reference_categories.tsv").read_text().splitlines():
        if line.startswith("#") or line.startswith("category\t"):
            continue
        cat, cgal, cgal_parts, human, human_parts = line.split("\t")
        ref[cat] = (cgal, human)
    out = ["| category | 1 − RI | CD | Hamming | parts | human parts | CGAL SDF 1 − RI | human vs human 1 − RI |",
           "|---|---|---|---|---|---|---|---|"]
    for line in text[header + 2:]:
        if not line.startswith("|"):
            break
        r = dict(zip(cols, [c.strip() for c in line.strip("|").split("|")]))
        cgal, human = ref.get(r["category"], ("–", "–"))
        out.append(f"| {r['category']} | {r['1 − RI']} | {r['CD']} | {r['Hamming']} | {r['parts']} | "
                   f"{r['human parts']} | {cgal} | {human} |")
    return "\n".join(out)


CAT_BEGIN, CAT_END = "<!-- categories:begin -->", "<!-- categories:end -->"


def replace_block(text, begin, end, body, path):
    if begin not in text or end not in text:
        sys.exit(f"headline.py: {path.relative_to(ROOT)} has no {begin} ... {end} block")
    return re.sub(re.escape(begin) + r".*?" + re.escape(end), lambda _: f"{begin}\n{body}\n{end}", text, flags=re.S)


def main():
    check = "--check" in sys.argv[1:]
    stale = []
    for path in TARGETS:
        text = path.read_text()
        new = replace_block(text, BEGIN, END, table(), path)
        if path.name == "results.md":
            new = replace_block(new, CAT_BEGIN, CAT_END, categories(), path)
        if new != text:
            stale.append(path)
            if not check:
                path.write_text(new)
    if check and stale:
        names = ", ".join(str(p.relative_to(ROOT)) for p in stale)
        sys.exit(f"headline.py: the results table in {names} is stale (run experiments/results/headline.py)")


if __name__ == "__main__":
    main()
