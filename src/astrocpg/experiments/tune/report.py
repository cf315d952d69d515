"""A tune's results for people: the chosen parameter sets with their provenance, and one HTML page.

Each chosen trial (the best feasible one, or every feasible Pareto-optimal one) becomes a
parameter set file that ``--params FILE`` loads; its opening comment says where it came
from (study, storage, objectives and their values, trial, seeds, search space, base set,
code). ``tune.html`` embeds its pictures (optimisation history, parameter importances,
the Pareto front) as ``data:`` URIs, so the page is one file.
"""

from __future__ import annotations

import html
import warnings
from pathlib import Path
from typing import Any, Protocol

import tomli_w

from .objectives import CONSTRAINTS, objective_info
from .space import trial_params

from .spec import TuneSpec


class TuneView(Protocol):
    """What the report reads of a finished tune (the runner's `TuneResult` is one): the result writes
    its report, so the report names only this and never imports the runner."""

    spec: TuneSpec
    study: Any
    name: str
    storage: str
    files: dict[str, Any]

    @property
    def best(self) -> list[Any]: ...

    @property
    def summary(self) -> dict[str, Any]: ...

REPORT_FILE = "tune.html"


def set_name(result: TuneView, trial: Any) -> str:
    return "best.toml" if len(result.spec.objectives) == 1 else f"pareto-trial-{trial.number}.toml"


def provenance(result: TuneView, trial: Any, command: str | None) -> list[str]:
    """The opening comment of a chosen set: where it came from, line by line."""
    spec = result.spec
    vals = ", ".join(f"{o} = {v:.6g}{' ' + objective_info(o)[1] if objective_info(o)[1] else ''} ({objective_info(o)[0]})"
                     for o, v in zip(spec.objectives, trial.values))
    cons = trial.user_attrs.get("constraints", {})
    walks = trial.user_attrs.get("walks", [])
    conds = sorted({(w["rate_hz"], w["terrain"], w["gait"] or "the paper's network") for w in walks})
    codes = result.study.user_attrs.get("codes", [])
    base = (spec.base_params or {}).get("version", "astrocpg-cpg-1.2 (the default)")
    lines = [
        f"Found by astrocpg tune: study {result.name!r}, trial {trial.number}",
        f"storage: {result.storage}",
        f"objectives: {vals}",
        f"constraints (all met, counts): {', '.join(f'{k} {v}' for k, v in cons.items()) or 'none'}",
        f"walks: {len(walks)} of {spec.duration_s:g} s at {'; '.join(f'{r:g} Hz {t} {g}' for r, t, g in conds)}",
        f"seeds: walk j of trial {trial.number} uses SeedSequence({spec.seed}, spawn_key=({trial.number}, j)): "
        f"{[w['seed'] for w in walks]}",
        f"search space: {', '.join(str(d) for d in spec.space)}; sampler {spec.sampler}, batch {spec.batch}",
        f"values: {', '.join(f'{k} = {v:.6g}' for k, v in trial.params.items())}",
        f"base set: {base}",
        f"code: {codes[-1] if codes else 'unknown'}",
    ]
    if command:
        lines.append(f"command: {command}")
    return lines


def write_sets(result: TuneView, out: Path, command: str | None = None) -> list[str]:
    """One parameter set file per chosen trial (earlier files of this tune replaced)."""

    for old in [*out.glob("pareto-trial-*.toml"), out / "best.toml"]:
        if old.exists():
            old.unlink()
    names = []
    for t in result.best:
        p = trial_params(result.spec.base_params, dict(t.params)).replace({}, version=f"{result.name}-trial-{t.number}")
        head = "".join(f"# {line}\n" for line in provenance(result, t, command))
        name = set_name(result, t)
        (out / name).write_text(head + "\n" + tomli_w.dumps(p.to_dict()))
        names.append(name)
    return names


# -- pictures ----------------------------------------------------------------------------------

def _plots(result: TuneView, out: Path) -> list[dict[str, str]]:
    """The report's pictures (PNG files in ``out``), each with a caption; a note where one cannot be drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import optuna
    from optuna.visualization import matplotlib as vm

    from ..outdir import save_figure

    spec = result.spec
    done = [t for t in result.study.get_trials(deepcopy=False) if t.state == optuna.trial.TrialState.COMPLETE]
    images: list[dict[str, str]] = []
    multi = len(spec.objectives) > 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # optuna's matplotlib plots are marked experimental
        for k, o in enumerate(spec.objectives):
            target = (lambda t, k=k: t.values[k]) if multi else None
            name = f"history_{o}.png"
            ax = vm.plot_optimization_history(result.study, target=target, target_name=o)
            ax.set_title(f"optimisation history: {o} ({objective_info(o)[0]})", fontsize=10)
            save_figure(ax.figure, out / name)
            images.append({"file": name, "caption": f"{o} of every complete trial and the best so far "
                                                    "(infeasible trials included)"})
            name = f"importances_{o}.png"
            if len(done) >= 2 and len(spec.space) >= 1:
                try:
                    ax = vm.plot_param_importances(result.study, target=target, target_name=o)
                    ax.set_title("", loc="left")  # (Optuna's own title, on the left: ours would overlap it)
                    ax.set_title(f"parameter importances for {o} (fANOVA)", fontsize=10)
                    save_figure(ax.figure, out / name)
                    images.append({"file": name, "caption": f"how much of {o}'s variance each parameter "
                                                            "explains (fANOVA over the complete trials)"})
                except (ValueError, RuntimeError) as e:
                    images.append({"file": "", "caption": f"importances for {o} not drawn: {e}"})
        if multi:
            ax = vm.plot_pareto_front(result.study, target_names=list(spec.objectives))
            if isinstance(ax, plt.Axes):
                save_figure(ax.figure, out / "pareto.png")
            images.append({"file": "pareto.png", "caption": "every complete trial; the feasible Pareto front "
                                                            "highlighted (infeasible trials grey)"})
        else:
            images.append({"file": "", "caption": "one objective: no Pareto front (give several objectives "
                                                  "for one)"})
    plt.close("all")
    return images


def render_html(result: TuneView, images: list[dict[str, str]], out: Path) -> str:
    from ..report import CSS, data_uri

    e = html.escape
    s = result.summary
    spec = result.spec
    rows = []
    for b in s["best"]:
        rows.append("<tr>" + "".join(f"<td>{e(str(x))}</td>" for x in (
            b["trial"], ", ".join(f"{k} = {v:.4g}" for k, v in b["values"].items()),
            ", ".join(f"{k} = {v:.4g}" for k, v in b["params"].items()),
            ", ".join(f"{k}: {v:g}" for k, v in b["constraints"].items()) or "none")) + "</tr>")
    figs = []
    for im in images:
        if im["file"]:
            figs.append(f'<figure><img src="{data_uri(out / im["file"])}" alt="{e(im["file"])}">'
                        f"<figcaption>{e(im['caption'])}</figcaption></figure>")
        else:
            figs.append(f'<p class="notrun">{e(im["caption"])}</p>')
    objs = "".join(f"<li><code>{e(o)}</code> ({e(objective_info(o)[0])}{', ' + e(objective_info(o)[1]) if objective_info(o)[1] else ''}): "
                   f"{e(objective_info(o)[2])}</li>" for o in spec.objectives)
    cons = "".join(f"<li><code>{e(c)}</code>: {e(CONSTRAINTS[c])} (met when 0)</li>" for c in spec.constraints) \
        or "<li>none</li>"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>astrocpg tune: {e(result.name)}</title>
<style>{CSS} figure {{ margin: 1em 0; }} figure img {{ max-width: 100%; border: 1px solid #ddd; }}</style></head>
<body>
<h1>astrocpg tune: {e(result.name)}</h1>
<p class="meta">storage <code>{e(result.storage)}</code>; {s['trials_complete']} complete trials of {s['trials_total']}
({s['trials_feasible']} meet every constraint); {s['walks_per_trial']} walks of {spec.duration_s:g} s per trial;
sampler {e(spec.sampler)}; code {e(", ".join(s['codes']))}</p>
<h2>Search space</h2>
<p>{e(", ".join(s['search_space']))}</p>
<h2>Objectives and constraints</h2>
<ul>{objs}</ul><ul>{cons}</ul>
<h2>Chosen</h2>
<table id="best-table"><tr><th>trial</th><th>objectives</th><th>values</th><th>constraints</th></tr>
{''.join(rows) or '<tr><td colspan="4">no trial meets every constraint</td></tr>'}</table>
<p>Files: {e(", ".join(set_name(result, t) for t in result.best) or "none")} (load with <code>--params FILE</code>).</p>
<h2>Pictures</h2>
{''.join(figs)}
</body></html>
"""


def write_report(result: TuneView, out: Path) -> dict[str, Any]:
    images = _plots(result, out)
    (out / REPORT_FILE).write_text(render_html(result, images, out))
    return {"report": REPORT_FILE, "images": [im["file"] for im in images if im["file"]]}
