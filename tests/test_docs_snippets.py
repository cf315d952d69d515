"""Every Python snippet in README.md and docs/*.md runs, and the figures its comments give hold.

A ```python block is run as written (in a fresh namespace, from an empty folder in which
`examples/` is the repository's), so a renamed function or argument in the code fails here.
A line whose comment is a number (or a number, a colon and prose), ``expr  # 648.5``, is
checked: ``expr`` must equal the number to the digits written (648.5: 648.45..648.55). A block that cannot
run on this machine is preceded by ``<!-- snippet: not run, REASON -->`` and only compiled;
a block that shows signatures rather than code is fenced as ``text``, not ``python``.

The README's fault example is run too: each fault must act while the robot walks.
"""

from __future__ import annotations

import ast
import json
import math
import re
import shlex
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
FENCE = re.compile(r"^```python\s*$")
NOT_RUN = re.compile(r"^<!-- snippet: not run, (?P<why>.+\S) -->$")
#: ``code  # 12.5`` or ``code  # 12.5: prose``: a comment that is a number, or a number and a colon.
FIGURE = re.compile(r"^(?P<code>.*?\S)\s+#\s*(?P<num>-?\d[\d_]*(?:\.\d+)?)\s*(?=$|:)")


def snippets() -> list[tuple[str, str, str | None]]:
    """(id, source, reason not run) of every python block, id = file:line."""
    out = []
    for doc in DOCS:
        lines = doc.read_text().splitlines()
        i = 0
        while i < len(lines):
            if FENCE.match(lines[i]):
                j = i + 1
                while j < len(lines) and lines[j].strip() != "```":
                    j += 1
                prev = next((lines[k] for k in range(i - 1, -1, -1) if lines[k].strip()), "")
                m = NOT_RUN.match(prev.strip())
                out.append((f"{doc.relative_to(ROOT)}:{i + 1}", "\n".join(lines[i + 1:j]), m["why"] if m else None))
                i = j
            i += 1
    return out


SNIPPETS = snippets()


def with_figure_checks(source: str) -> tuple[str, int]:
    """The source with each ``expr  # NUMBER`` line turned into a check; the number of checks."""
    out, n = [], 0
    for line in source.splitlines():
        m = FIGURE.match(line)
        if m:
            code = m["code"]
            try:
                ast.parse(code.strip(), mode="eval")
            except SyntaxError:
                pass  # a statement or part of one: the comment is prose
            else:
                indent = line[: len(line) - len(line.lstrip())]
                line = f"{indent}__figure__({code.strip()}, {m['num']!r}, {code.strip()!r})"
                n += 1
        out.append(line)
    return "\n".join(out), n


def figure_check(value: object, written: str, code: str) -> None:
    decimals = len(written.split(".")[1]) if "." in written else 0
    half = 0.5 * 10.0 ** -decimals
    assert isinstance(value, (int, float)) and not isinstance(value, bool), f"{code} = {value!r}, not a number"
    assert math.isfinite(value) and abs(value - float(written)) <= half + 1e-12, \
        f"{code} = {value!r}; the doc says {written} (+-{half:g})"


def test_the_docs_have_snippets() -> None:
    ids = [i for i, _, _ in SNIPPETS]
    assert any(i.startswith("README.md:") for i in ids) and any(i.startswith("docs/architecture.md:") for i in ids)


@pytest.mark.parametrize("ident, source, why", SNIPPETS, ids=[i for i, _, _ in SNIPPETS])
def test_snippet_runs(ident: str, source: str, why: str | None, tmp_path: Path,
                      monkeypatch: pytest.MonkeyPatch) -> None:
    code, _ = with_figure_checks(source)
    compiled = compile(code, ident, "exec")
    if why is not None:
        pytest.skip(f"compiled only: {why}")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MUJOCO_GL", "egl")
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    exec(compiled, {"__name__": "__snippet__", "__figure__": figure_check})


def test_figure_comments_are_found() -> None:
    """The README's snippet states figures, and they are checked (not silently skipped)."""
    readme = next(s for i, s, _ in SNIPPETS if i.startswith("README.md:"))
    assert with_figure_checks(readme)[1] >= 1


# ----------------------------------------------------------------- the README's fault example
def readme_fault_command() -> list[str]:
    text = (ROOT / "README.md").read_text()
    m = re.search(r"^`(astrocpg walk [^`\[|]*--fault [^`\[|]*)`", text, re.M)  # not the usage line
    assert m, "the README has no `astrocpg walk ... --fault ...` example"
    return shlex.split(m.group(1))


def test_readme_fault_example_acts_while_walking(tmp_path: Path) -> None:
    """Run as written (with --out in a temporary folder): every fault starts while the input
    drives the walk (not in a 5 Hz stand), the robot walks before each fault, and walks on."""
    from astrocpg.cli import main

    argv = readme_fault_command()[1:]
    if "--out" in argv:
        k = argv.index("--out")
        del argv[k:k + 2]
    assert main([*argv, "--out", str(tmp_path / "f"), "--no-progress"]) == 0
    s = json.loads((tmp_path / "f" / "summary.json").read_text())
    assert s["faults"] and not s["fell"]
    segs = s["fault_segments"]
    ticks = (tmp_path / "f" / "ticks.csv").read_text().splitlines()
    header = ticks[0].split(",")
    t_col, r_col = header.index("time_s"), header.index("rate_hz")
    rows = [r.split(",") for r in ticks[1:]]
    for f in s["faults"]:
        before = [float(r[r_col]) for r in rows if f["time_s"] - 1.0 <= float(r[t_col]) < f["time_s"]]
        assert before and min(before) >= 20.0, f"{f['spec']}: input {min(before, default=None)} Hz before it, not walking"
        seg = next(g for g in segs if g["t1_s"] == f["time_s"])
        assert seg["speed_m_s"] > 0.03, f"not walking before {f['spec']}: {seg}"
    # a dropout stops the robot and it walks again; after the last fault it walks on (a stuck
    # coxa slows and turns the robot, it does not stop it)
    assert all(d["stopped"] and d["walking_again_after_return_s"] is not None for d in s["dropouts"]), s["dropouts"]
    # the README's figures for this example (seed 1): 6.3 cm/s before the first fault, walking
    # again 0.9 s after the input returns (stated tolerance: the digit written, +-0.1)
    assert abs(100 * segs[0]["speed_m_s"] - 6.3) <= 0.1, segs[0]
    assert abs(s["dropouts"][0]["walking_again_after_return_s"] - 0.9) <= 0.1, s["dropouts"]
    assert segs[-1]["speed_m_s"] > 0.03 and segs[-1]["faults_acting"], segs[-1]


def test_readme_names_the_front_door() -> None:
    """The README's list of `astrocpg.__all__` is the package's, name for name."""
    import astrocpg

    text = (ROOT / "README.md").read_text()
    m = re.search(r"The front door \(`astrocpg\.__all__`\):(.*?)the one exception type", text, re.S)
    assert m, "the README no longer lists the front door"
    body = re.sub(r"\(the experiments, with[^)]*\)", "", m.group(1))  # the keywords' names are not in it
    listed = set(re.findall(r"`([A-Za-z_]\w*)`", body))
    assert listed == set(astrocpg.__all__), (sorted(set(astrocpg.__all__) - listed), sorted(listed - set(astrocpg.__all__)))


def test_the_slurm_snippets_batch_script_is_the_one_the_docs_show() -> None:
    """docs/cluster.md's SLURM snippet can only be compiled here (no SLURM cluster to submit to),
    but its SLURMCluster call runs without one: built as the doc writes it, its worker jobs'
    batch script has the #SBATCH lines, the prologue and the worker command the doc's prose quotes."""
    ident, source = next((i, s) for i, s, _ in SNIPPETS if i.startswith("docs/cluster.md:") and "SLURMCluster(" in s)
    tree = ast.parse(source)
    call = next(node for node in tree.body if isinstance(node, ast.Assign)
                and isinstance(node.value, ast.Call) and getattr(node.value.func, "id", "") == "SLURMCluster")
    imports = [node for node in tree.body if isinstance(node, ast.ImportFrom) and node.module == "dask_jobqueue"]
    namespace: dict[str, object] = {}
    exec(compile(ast.Module(body=[*imports, call], type_ignores=[]), ident, "exec"), namespace)
    cluster = namespace["cluster"]
    try:
        script = cluster.job_script().splitlines()  # type: ignore[attr-defined]
    finally:
        cluster.close()  # type: ignore[attr-defined]
    prose = (ROOT / "docs" / "cluster.md").read_text()
    quoted = re.search(r"`(#SBATCH [^`]+)`, the prologue,\s+then\s+`(python -m [^`]+?) tcp://", prose)
    assert quoted, "docs/cluster.md no longer quotes the batch script"
    directives = re.findall(r"--\S+|-\w \S+", quoted[1])  # -p normal, --mem=2G, ...
    assert directives and all(f"#SBATCH {d}" in script for d in directives), (directives, script)
    prologue = ast.literal_eval(next(k.value for k in call.value.keywords if k.arg == "job_script_prologue"))
    worker = next(i for i, line in enumerate(script) if line.startswith(quoted[2] + " tcp://"))
    assert script[worker - len(prologue):worker] == prologue, script
