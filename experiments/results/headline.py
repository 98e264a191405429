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


def md_table(lines, first_column):
    """The rows of the Markdown table whose header starts with `| first_column |`, as dicts by column."""
    header = next(i for i, l in enumerate(lines) if l.startswith(f"| {first_column} |"))
    cols = [c.strip() for c in lines[header].strip("|").split("|")]
    rows = []
    for line in lines[header + 2:]:
        if not line.startswith("|"):
            break
        rows.append(dict(zip(cols, [c.strip() for c in line.strip("|").split("|")])))
    return rows


def dev_rows():
    lines = (RESULTS / "psb_dev.md").read_text().splitlines()
    stamp = re.search(r"from commit (\S+).* on (\d{4}-\d\d-\d\d)", lines[0])
    rows = {r["set"]: r for r in md_table(lines, "set")}
    return rows, stamp.group(1), stamp.group(2)


def tsv_rows(name):
    """The data rows of a TSV in experiments/results (comment lines and the header skipped), as lists."""
    lines = [l for l in (RESULTS / name).read_text().splitlines() if l and not l.startswith("#")]
    return [line.split("\t") for line in lines[1:]]


def reference_rows():
    return [tuple(r) for r in tsv_rows("reference_methods.tsv")]


def table():
    rows, commit, date = dev_rows()
    out = [f"| PSB dev split, {rows['all']['models']} models (lower is better) | 1 − RI | CD | Hamming | GCE | LCE | parts |",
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
    ref = {cat: (cgal, human) for cat, cgal, _, human, _ in tsv_rows("reference_categories.tsv")}
    out = ["| category | 1 − RI | CD | Hamming | parts | human parts | CGAL SDF 1 − RI | human vs human 1 − RI |",
           "|---|---|---|---|---|---|---|---|"]
    for r in md_table((RESULTS / "psb_dev.md").read_text().splitlines(), "category"):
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
