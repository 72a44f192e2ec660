"""The docs say what the repository holds.

- The README's results block quotes the committed metrics, each number with its file and key.
- History lives in docs/notebook.md alone: no other doc, parameter file or source narrates it.
- Every relative link in README.md and docs/*.md reaches a file of the repository (or an
  output that dvc.yaml declares) and, for a Markdown page, a heading that exists.
- Each row of the README's equation table names a function whose docstring cites that equation.

Fast: text, JSON, YAML and Python source are read; nothing is imported, rendered or run but
`git ls-files`.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import unicodedata
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
NOTEBOOK = DOCS / "notebook.md"
METRICS = ROOT / "data" / "metrics"
METRIC_FILES = ("train.json", "evaluate.json", "study.json", "baselines.json", "pooled.json")


# ---- the results block ---------------------------------------------------------------------

BEGIN, END = "<!-- results:begin -->", "<!-- results:end -->"
SOURCE = re.compile(r"`(?P<file>[a-z]+\.json): (?P<key>[^`]+)`")
# One number per value cell: a minus sign and thousands commas allowed, then a unit: % (a
# fraction shown in per cent) or × (a ratio).
VALUE = re.compile(
    r"(?P<sign>[−-])?(?P<int>\d{1,3}(?:,\d{3})+|\d+)(?P<frac>\.\d+)?\s*(?P<unit>%|×)?"
)


def table_rows(lines: list[str]) -> list[list[str]]:
    """The body rows of a Markdown table, as stripped cells (header and rule dropped)."""
    rows = [line.strip() for line in lines if line.strip().startswith("|")]
    cells = [[c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]] for row in rows]
    return [c for c in cells[1:] if not all(set(x) <= set("-: ") for x in c)]


def results_block(text: str) -> list[list[str]]:
    assert text.count(BEGIN) == 1 and text.count(END) == 1, f"README needs one {BEGIN} … {END}"
    body = text.split(BEGIN, 1)[1].split(END, 1)[0]
    rows = table_rows(body.splitlines())
    assert rows, "the results block has no table rows"
    return rows


def lookup(data, key: str):
    """data[key], where key is dotted (``final.success_by_start.abduction``); a dict key may
    itself hold a dot (``lambda_0.8``), so the longest key present wins at each level."""
    parts = key.split(".")
    while parts:
        if not isinstance(data, dict):
            raise KeyError(key)
        for n in range(len(parts), 0, -1):
            name = ".".join(parts[:n])
            if name in data:
                data, parts = data[name], parts[n:]
                break
        else:
            raise KeyError(key)
    return data


def mismatches(rows: list[list[str]], metrics: dict[str, dict]) -> list[str]:
    """Every disagreement between the block's rows and the metrics, one line each."""
    found = []
    for row in rows:
        if len(row) != 3:
            found.append(f"{row}: needs three cells (result | value | source)")
            continue
        what, value, source = row
        if re.search(r"\d", what):
            found.append(f"{what!r}: a number outside the value cell is not checked; spell it")
        src = SOURCE.fullmatch(source)
        if src is None or src["file"] not in metrics:
            found.append(f"{what!r}: source {source!r} is not `FILE.json: key` of {METRIC_FILES}")
            continue
        shown = VALUE.fullmatch(value)
        if shown is None:
            found.append(f"{what!r}: value {value!r} is not one number (with % or ×)")
            continue
        try:
            metric = lookup(metrics[src["file"]], src["key"])
        except KeyError:
            found.append(f"{what!r}: {source} names no metric")
            continue
        if isinstance(metric, bool) or not isinstance(metric, int | float):
            found.append(f"{what!r}: {source} is {metric!r}, not a number")
            continue
        frac = shown["frac"] or ""
        number = float(shown["int"].replace(",", "") + frac) * (-1 if shown["sign"] else 1)
        expected = metric * 100 if shown["unit"] == "%" else metric
        # Equal to the printed precision: within half a unit of the last printed digit.
        half_unit = 0.5 * 10.0 ** -max(len(frac) - 1, 0)
        if abs(expected - number) > half_unit + 1e-9:
            found.append(f"{what!r}: README says {value}, {source} is {metric!r}")
    return found


def committed_metrics() -> dict[str, dict]:
    return {name: json.loads((METRICS / name).read_text()) for name in METRIC_FILES}


def test_readme_results_are_the_committed_metrics():
    rows = results_block(README.read_text(encoding="utf-8"))
    assert mismatches(rows, committed_metrics()) == []


def test_a_changed_metric_fails_the_results_check():
    rows = results_block(README.read_text(encoding="utf-8"))
    for row in rows:
        src = SOURCE.fullmatch(row[2])
        metrics = committed_metrics()
        parent_key, _, leaf = src["key"].rpartition(".")
        parent = lookup(metrics[src["file"]], parent_key) if parent_key else metrics[src["file"]]
        parent[leaf] = parent[leaf] + 1  # 1 is 100 points of a rate, more than any print hides
        assert any(src["key"] in line for line in mismatches(rows, metrics)), row


def test_the_results_check_reads_units_and_precision():
    metrics = {
        "train.json": {"a": {"b": 0.5922}, "c.d": 2.0684, "n": 590861, "gap": -0.0075},
        "evaluate.json": {},
    }
    ok = [
        ["rate", "59 %", "`train.json: a.b`"],
        ["gap", "−1 %", "`train.json: gap`"],
        ["ratio", "2.07×", "`train.json: c.d`"],
        ["count", "590,861", "`train.json: n`"],
    ]
    assert mismatches(ok, metrics) == []
    bad = [
        ["rate", "60 %", "`train.json: a.b`"],
        ["ratio", "2.1×", "`train.json: c.d`"],  # 2.0684 prints as 2.1, so this one holds
        ["two numbers", "1 of 8", "`train.json: n`"],
        ["missing", "3", "`train.json: a.x`"],
        ["a number: 50", "590,861", "`train.json: n`"],
        ["gap", "1 %", "`train.json: gap`"],  # the sign is read
    ]
    found = mismatches(bad, metrics)
    assert len(found) == 5, found
    assert not any("'ratio'" in line for line in found)


# ---- history stays in the notebook ---------------------------------------------------------

# The words are split so that this file does not match itself.
HISTORY = re.compile(
    r"\b(?:" + "sess" + r"ions?|rounds?\s+\d+|" + "proto" + r"types?|" + "sit" + r"tings?|"
    r"the\s+" + "iss" + r"ue)\b",
    re.IGNORECASE,
)
ALLOWED = re.compile(r"""scope\s*=\s*["']""" + "sess" + r"""ion["']""")
SCANNED = (
    "README.md",
    "docs",
    "params.yaml",
    "dvc.yaml",
    "homing",
    "pipeline",
    "tests",
    "benchmarks",
)


def scanned_files() -> list[Path]:
    files = []
    for name in SCANNED:
        path = ROOT / name
        found = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
        files += [p for p in found if "__pycache__" not in p.parts and p != NOTEBOOK]
    return files


def history_hits() -> list[str]:
    hits = []
    for path in scanned_files():
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue  # a binary file tells no history
        for n, line in enumerate(text.splitlines(), 1):
            for m in HISTORY.finditer(ALLOWED.sub("", line)):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {m.group(0)!r}: {line.strip()}")
    return hits


def test_history_is_told_only_in_the_notebook():
    hits = history_hits()
    assert not hits, "history words outside docs/notebook.md:\n" + "\n".join(hits)


def test_the_history_check_sees_the_words():
    words = [
        "a " + "Sess" + "ion's result",
        "as in " + "round" + " 7",
        "the " + "proto" + "type",
        "one " + "sit" + "ting",
        "the " + "iss" + "ue's target",
        "rounds" + " 3-5",
    ]
    assert all(HISTORY.search(w) for w in words)
    fine = [
        '@pytest.fixture(scope="' + "sess" + 'ion")',
        "the median of 30 paired rounds",
        "a round trip",
        "possession",
        "protocol",
    ]
    assert not any(HISTORY.search(ALLOWED.sub("", w)) for w in fine)


# ---- links ---------------------------------------------------------------------------------

FENCE = re.compile(r"^(```|~~~).*?^\1", re.MULTILINE | re.DOTALL)
CODE = re.compile(r"`[^`\n]*`")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\[\]]*\])*\]\(\s*<?([^()\s<>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z0-9+.-]*:")


def prose(text: str) -> str:
    """Markdown without code blocks and code spans, where link syntax means nothing."""
    return CODE.sub("", FENCE.sub("", text))


def slug(heading: str) -> str:
    """GitHub's heading anchor: lower case, only letters, digits, '_', '-' and spaces kept,
    spaces to '-'."""
    text = re.sub(r"[*`]|\[([^\]]*)\]\([^)]*\)", r"\1", heading.strip()).lower()
    kept = "".join(
        c for c in text if c in "-_ " or unicodedata.category(c)[0] in "LM" or c.isdecimal()
    )
    return kept.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    for line in FENCE.sub("", path.read_text(encoding="utf-8")).splitlines():
        m = re.match(r"#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            base = slug(m.group(1))
            n = seen.get(base, 0)
            seen[base] = n + 1
            seen.setdefault(f"{base}-{n}" if n else base, 1)
    return set(seen)


def repo_files() -> set[str]:
    try:
        out = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git work tree")
    return {line for line in out.splitlines() if (ROOT / line).exists()}


def dvc_outputs() -> set[str]:
    """Every path a stage of dvc.yaml writes: it may be absent until `dvc repro` runs."""
    stages = yaml.safe_load((ROOT / "dvc.yaml").read_text())["stages"]
    paths = set()
    for stage in stages.values():
        for kind in ("outs", "metrics", "plots"):
            for entry in stage.get(kind, []):
                paths.add(entry if isinstance(entry, str) else next(iter(entry)))
    return {p.rstrip("/") for p in paths}


def pages() -> list[Path]:
    """The hand-written pages and the pipeline's reports, whose links point into both."""
    reports = [p for p in (ROOT / "data/report.md", ROOT / "data/study.md") if p.exists()]
    return [README, *sorted(DOCS.glob("*.md")), *reports]


def broken_links() -> list[str]:
    files, outputs = repo_files(), dvc_outputs()
    dirs = {parent.as_posix() for f in files for parent in Path(f).parents}
    broken = []
    for page in pages():
        for target in LINK.findall(prose(page.read_text(encoding="utf-8"))):
            if SCHEME.match(target):
                continue  # a web address: not ours to check offline
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            where = f"{page.relative_to(ROOT)}: ({target})"
            try:
                rel = dest.relative_to(ROOT).as_posix()
            except ValueError:
                broken.append(f"{where}: leaves the repository")
                continue
            declared = any(rel == o or rel.startswith(o + "/") for o in outputs)
            if rel not in files and rel not in dirs and not declared:
                broken.append(f"{where}: no such file in git or among dvc.yaml's outputs")
                continue
            if anchor and dest.suffix == ".md" and dest.exists() and anchor not in anchors(dest):
                broken.append(f"{where}: no heading with anchor #{anchor}")
    return broken


def test_every_relative_link_resolves():
    broken = broken_links()
    assert not broken, "\n".join(broken)


def test_the_link_check_sees_links():
    text = "See [a](docs/x.md#b), ![c](data/y.gif) and `[not](a link)`.\n```\n[no](z)\n```\n"
    assert LINK.findall(prose(text)) == ["docs/x.md#b", "data/y.gif"]
    assert slug("2026-12-12 — five stored views and the stall cost") == (
        "2026-12-12--five-stored-views-and-the-stall-cost"
    )
    assert slug("Thresholds (stage `calibrate`)") == "thresholds-stage-calibrate"


def test_the_readme_shows_the_learning_animation():
    # data/figures/learning.gif is written by the analyze stage (an output of dvc.yaml).
    assert "](data/figures/learning.gif)" in README.read_text(encoding="utf-8")


# ---- the equation table --------------------------------------------------------------------

LABEL = re.compile(r"eq\.\s*\d+|Fig\.\s*\d+|IV-[A-L]")


def equation_rows() -> list[list[str]]:
    text = README.read_text(encoding="utf-8")
    section = re.search(
        r"^## The model, and where each equation lives$(.*?)^## ", text, re.MULTILINE | re.DOTALL
    )
    assert section, "README has no section 'The model, and where each equation lives'"
    rows = table_rows(section.group(1).splitlines())
    assert rows, "the equation table has no rows"
    return rows


def docstring(dotted: str) -> str:
    """The docstring of homing.pkg.module.Name[.attr], read from the source, not imported."""
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        source = ROOT.joinpath(*parts[:n]).with_suffix(".py")
        if source.is_file():
            break
    else:
        raise AssertionError(f"{dotted}: no module")
    node: ast.AST = ast.parse(source.read_text(encoding="utf-8"))
    for name in parts[n:]:
        kinds = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)
        found = [c for c in ast.iter_child_nodes(node) if isinstance(c, kinds) and c.name == name]
        assert found, f"{dotted}: no {name} in {source.relative_to(ROOT)}"
        node = found[0]
    return ast.get_docstring(node) or ""


def test_each_equation_lives_where_the_readme_says():
    wrong = []
    for equation, _what, where in equation_rows():
        target = where.strip("`")
        labels = LABEL.findall(equation)
        assert labels, f"row {equation!r} names no equation"
        doc = docstring(target)
        for label in labels:
            pattern = re.escape(label).replace(r"\ ", r"\s*")
            if not re.search(rf"(?i){pattern}(?!\d)", doc):
                wrong.append(f"{target}: its docstring does not cite {label}")
    assert not wrong, "\n".join(wrong)
