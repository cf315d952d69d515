"""The reproduction report: one self-contained HTML page, its Markdown twin, and claims.json.

``render_html`` embeds every image as a ``data:`` URI and loads nothing else (no scripts,
no fonts, no style sheets from elsewhere), so the page can be mailed or archived as one
file. Two tables come first: the paper's claims (its words, the rule, what was measured,
whether it holds) and what this project adds beyond the paper; then each figure beside its
rows, the parameter set, the seeds, the versions, the machine and the run times.

The report is a plain dict (``reproduce.py`` builds it; the rows come from ``claims.judge``):

    {"title", "created_utc", "quick", "total_s", "command", "parts": [part, ...], "claims": [row, ...],
     "counts": {"paper": {...}, "beyond": {...}}, "params": {"version", "values"}, "versions", "machine"}
    part = {"name", "figure", "title", "status" ("ran" | "reused" | "not run" | "failed"), "reason",
            "run_s", "seeds", "inputs", "images": [{"file", "caption"}], "measurements": {...}, "dir"}
    row = {"id", "figure", "table" ("paper" | "beyond"), "kind" ("claim" | "estimate"), "source", "claim",
           "rule", "reads": {"part", "keys"}, "values", "measured", "holds" (true | false | null), "status"}
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

CSS = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 2em auto; max-width: 1200px;
       color: #222; line-height: 1.45; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 2em; }
.meta { color: #555; font-size: 0.9em; }
.part { display: flex; flex-wrap: wrap; gap: 1.5em; align-items: flex-start; }
.part figure { flex: 1 1 520px; margin: 0; }
.part figure img { max-width: 100%; border: 1px solid #ddd; }
.part .claims { flex: 1 1 360px; }
blockquote { margin: 0.4em 0 0.2em 0; padding: 0.3em 0.8em; border-left: 4px solid #8aa; background: #f4f8f8;
             font-style: italic; }
.measured { margin: 0.2em 0 1em 0; font-size: 0.95em; }
.holds { font-weight: bold; padding: 0 0.4em; border-radius: 3px; }
.yes { background: #d8f3d8; color: #185218; } .no { background: #f8d8d8; color: #7a1414; }
.na { background: #eee; color: #555; }
table { border-collapse: collapse; width: 100%; font-size: 0.92em; margin: 0.6em 0; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.5em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
code { font-size: 0.9em; }
details { margin: 0.6em 0; }
.notrun { color: #7a5a00; background: #fff6dc; padding: 0.4em 0.8em; border: 1px solid #ecd9a0; }
"""


#: claims.json's format: a version, the run, the counts per table, and every row.
CLAIMS_SCHEMA = "astrocpg-claims/1"
TABLES = (("paper", "The paper's claims", "claim (the paper's words)"),
          ("beyond", "Beyond the paper", "what astrocpg adds"))


def holds_text(row: dict[str, Any]) -> str:
    """yes / no for a judged claim; "not run" or "estimate" for a row without a verdict."""
    h = row["holds"]
    if h is True:
        return "yes"
    if h is False:
        return "no"
    return "estimate" if row.get("kind") == "estimate" else "not run"


def _holds_html(row: dict[str, Any]) -> str:
    h = row["holds"]
    cls = "yes" if h is True else "no" if h is False else "na"
    return f'<span class="holds {cls}">{holds_text(row)}</span>'


def data_uri(path: Path) -> str:
    mime = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".svg": "image/svg+xml"}
    kind = mime.get(path.suffix.lower(), "application/octet-stream")
    return f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def all_claims(report: dict[str, Any]) -> list[dict[str, Any]]:
    """Every judged row, both tables, in the order of claims.CLAIMS."""
    return list(report.get("claims", []))


def claims_document(report: dict[str, Any]) -> dict[str, Any]:
    """claims.json: the run, the counts per table, and every row."""
    return {"schema": CLAIMS_SCHEMA, "title": report["title"], "command": report.get("command", ""),
            "created_utc": report.get("created_utc", ""), "quick": report.get("quick", False),
            "params_version": report.get("params", {}).get("version"), "counts": report.get("counts", {}),
            "claims": all_claims(report)}


def counts_sentence(report: dict[str, Any]) -> str:
    """"The paper's claims: 14 of 14 hold (and 1 estimate, not a claim); beyond the paper: 5 of 5 hold"."""
    bits = []
    for table, title, _ in TABLES:
        n = report.get("counts", {}).get(table)
        if not n or not (n["claims"] or n["estimates"]):
            continue
        bits.append(f"{title[0].lower() + title[1:]}: {n['hold']} of {n['claims']} hold"
                    + (f", {n['fail']} fail" if n["fail"] else "") + (f", {n['not_run']} not run" if n["not_run"] else "")
                    + (f" (and {n['estimates']} estimate, not a claim)" if n["estimates"] else ""))
    text = "; ".join(bits)
    return text[:1].upper() + text[1:]


def _kv_table(d: dict[str, Any], head: tuple[str, str]) -> str:
    rows = "".join(f"<tr><td><code>{html.escape(str(k))}</code></td><td>{html.escape(_fmt(v))}</td></tr>"
                   for k, v in d.items())
    return f"<table><tr><th>{head[0]}</th><th>{head[1]}</th></tr>{rows}</table>"


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return ", ".join(_fmt(x) for x in v)
    if isinstance(v, dict):
        return ", ".join(f"{k}: {_fmt(x)}" for k, x in v.items())
    return str(v)


def _seeds(v: Any) -> str:
    """A part's seeds, runs of three or more consecutive ones as a range: ``0-255`` (the
    report listed Fig. 3's 256 seeds one by one), ``1-3, 7``."""
    if not isinstance(v, (list, tuple)) or not all(isinstance(x, int) and not isinstance(x, bool) for x in v):
        return _fmt(v)
    out: list[str] = []
    i = 0
    while i < len(v):
        j = i
        while j + 1 < len(v) and v[j + 1] == v[j] + 1:
            j += 1
        out += [f"{v[i]}-{v[j]}"] if j - i >= 2 else [str(x) for x in v[i:j + 1]]
        i = j + 1
    return ", ".join(out)


def _rows_of(report: dict[str, Any], part: dict[str, Any]) -> list[dict[str, Any]]:
    return [c for c in all_claims(report) if c.get("reads", {}).get("part") == part["name"]]


def render_html(report: dict[str, Any], root: Path) -> str:
    """The whole page; image files are read from ``root / part["dir"] / image["file"]``."""
    e = html.escape
    parts_html = []
    for p in report["parts"]:
        head = f'<h2 id="{e(p["name"])}">{e(p["figure"])}: {e(p["title"])}</h2>'
        status = (f'<p class="meta">{e(p["status"])} in {p.get("run_s", 0.0):.1f} s'
                  + (f'; seeds {e(_seeds(p["seeds"]))}' if p.get("seeds") else "")
                  + (f'; {e(_fmt(p["inputs"]))}' if p.get("inputs") else "") + "</p>")
        if p["status"] in ("not run", "failed"):
            note = f'<p class="notrun">{e(p["status"].capitalize())}: {e(p.get("reason") or "")}</p>'
        else:
            note = ""
        figs = []
        for im in p.get("images", []):
            path = root / p["dir"] / im["file"]
            if path.is_file():
                figs.append(f'<figure><img src="{data_uri(path)}" alt="{e(im.get("caption", im["file"]))}">'
                            f'<figcaption class="meta">{e(im.get("caption", ""))}</figcaption></figure>')
        claims = "".join(
            f'<blockquote>{e(c["claim"])}</blockquote><p class="meta">{e(c["source"])}</p>'
            f'<p class="measured">Rule: {e(c["rule"])}</p>'
            f'<p class="measured">Measured: {e(c["measured"])} &mdash; holds: {_holds_html(c)}</p>'
            for c in _rows_of(report, p))
        body = f'<div class="part">{"".join(figs)}<div class="claims">{claims}</div></div>'
        parts_html.append(head + status + note + body)

    tables = []
    for table, title, words in TABLES:
        rows = [c for c in all_claims(report) if c["table"] == table]
        if not rows:
            continue
        cells = "".join(
            f'<tr><td>{e(c["figure"])}</td><td>{e(c["claim"])}</td><td>{e(c["rule"])}</td>'
            f'<td>{e(c["measured"])}</td><td>{_holds_html(c)}</td></tr>' for c in rows)
        ident = "claims-table" if table == "paper" else f"{table}-table"
        tables.append(f'<h2 id="{table}">{e(title)}</h2>'
                      f'<table id="{ident}"><tr><th>figure</th><th>{e(words)}</th><th>rule</th>'
                      f'<th>measured</th><th>holds</th></tr>{cells}</table>')
    times = {p["figure"] + " " + p["name"]: f'{p.get("run_s", 0.0):.1f} s ({p["status"]})' for p in report["parts"]}
    seeds = {p["figure"]: _seeds(p["seeds"]) for p in report["parts"] if p.get("seeds")}
    params = report.get("params", {})
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{e(report["title"])}</title>
<style>{CSS}</style></head>
<body>
<h1>{e(report["title"])}</h1>
<p class="meta">{e(report.get("subtitle", ""))}</p>
<p class="meta">Made {e(report.get("created_utc", ""))} by <code>{e(report.get("command", ""))}</code>
{"(quick: fewer trials than the paper)" if report.get("quick") else "(the paper's trial counts)"};
total run time {report.get("total_s", 0.0):.1f} s.</p>
<p id="verdict"><strong>{e(counts_sentence(report))}</strong></p>
{"".join(tables)}
{"".join(parts_html)}
<h2 id="parameters">Parameter set {e(str(params.get("version", "")))}</h2>
<details><summary>every value of the set ({len(params.get("values", {}))} values)</summary>
{_kv_table(params.get("values", {}), ("key", "value"))}
</details>
<h2 id="seeds">Seeds</h2>
{_kv_table(seeds, ("figure", "seeds"))}
<h2 id="versions">Versions</h2>
{_kv_table(report.get("versions", {}), ("package", "version"))}
<h2 id="machine">Machine</h2>
{_kv_table(report.get("machine", {}), ("", ""))}
<h2 id="times">Run times</h2>
{_kv_table(times, ("part", "wall time"))}
</body></html>
"""


def render_markdown(report: dict[str, Any]) -> str:
    """The same report in Markdown; images are linked (relative to the report's folder)."""
    def cell(s: Any) -> str:
        return str(s).replace("|", "\\|").replace("\n", " ")

    lines = [f"# {report['title']}", "", report.get("subtitle", ""), "",
             f"Made {report.get('created_utc', '')} by `{report.get('command', '')}`"
             + (" (quick: fewer trials than the paper)." if report.get("quick") else " (the paper's trial counts)."),
             f"Total run time {report.get('total_s', 0.0):.1f} s.", "", f"**{counts_sentence(report)}**"]
    for table, title, words in TABLES:
        rows = [c for c in all_claims(report) if c["table"] == table]
        if not rows:
            continue
        lines += ["", f"## {title}", "", f"| figure | {words} | rule | measured | holds |", "|---|---|---|---|---|"]
        lines += [f"| {cell(c['figure'])} | {cell(c['claim'])} | {cell(c['rule'])} | {cell(c['measured'])} | "
                  f"{holds_text(c)} |" for c in rows]
    for p in report["parts"]:
        lines += ["", f"## {p['figure']}: {p['title']}", "",
                  f"{p['status']} in {p.get('run_s', 0.0):.1f} s"
                  + (f"; seeds {_seeds(p['seeds'])}" if p.get("seeds") else "")
                  + (f"; {_fmt(p['inputs'])}" if p.get("inputs") else "") + "."]
        if p["status"] in ("not run", "failed"):
            lines += ["", f"**{p['status'].capitalize()}**: {p.get('reason') or ''}"]
        for im in p.get("images", []):
            lines += ["", f"![{im.get('caption', im['file'])}]({p['dir']}/{im['file']})"]
        for c in _rows_of(report, p):
            lines += ["", f"> {c['claim']}", "", f"({c['source']}) Rule: {c['rule']}", "",
                      f"Measured: {c['measured']} (holds: {holds_text(c)})"]
    params = report.get("params", {})
    lines += ["", f"## Parameter set {params.get('version', '')}", "", "| key | value |", "|---|---|"]
    lines += [f"| `{k}` | {cell(_fmt(v))} |" for k, v in params.get("values", {}).items()]
    for title, key in (("Versions", "versions"), ("Machine", "machine")):
        lines += ["", f"## {title}", "", "| | |", "|---|---|"]
        lines += [f"| {k} | {cell(_fmt(v))} |" for k, v in report.get(key, {}).items()]
    lines += ["", "## Run times", "", "| part | wall time |", "|---|---|"]
    lines += [f"| {p['figure']} {p['name']} | {p.get('run_s', 0.0):.1f} s ({p['status']}) |" for p in report["parts"]]
    return "\n".join(lines) + "\n"


def write_report(report: dict[str, Any], out: Path) -> dict[str, str]:
    """report.html, report.md and claims.json in ``out`` (the folder that holds the parts)."""
    (out / "report.html").write_text(render_html(report, out))
    (out / "report.md").write_text(render_markdown(report))
    (out / "claims.json").write_text(json.dumps(claims_document(report), indent=2, allow_nan=False) + "\n")
    return {"html": "report.html", "markdown": "report.md", "claims": "claims.json"}
