"""tune.html as a user reads it: the chosen set's file named, each picture with one title."""

from __future__ import annotations

from pathlib import Path

import optuna  # noqa: F401  (the test extra installs it: a missing one fails here, not skips)


def test_the_report_names_the_set_files_it_sits_beside_and_each_picture_has_one_title(tmp_path: Path,
                                                                                      monkeypatch) -> None:
    """'Files: best.toml' (it said 'Files: none' beside the best.toml written with it: the report was
    rendered before the tune's file list was made), and the importances picture's title is ours
    alone (Optuna's, on the left, was drawn over it)."""
    import astrocpg.experiments.outdir as outdir_mod
    from astrocpg.experiments.tune.runner import tune

    figures = []
    real = outdir_mod.save_figure

    def keep(fig, path, dpi=110):
        figures.append((Path(path).name, [(a.get_title(loc="left"), a.get_title()) for a in fig.axes]))
        real(fig, path, dpi)

    monkeypatch.setattr(outdir_mod, "save_figure", keep)
    r = tune(param=["motor.coxa_delay=10:30"], trials=3, seeds=1, duration_s=1.0, processes=1, progress=False,
             out=tmp_path / "t")
    files = r.save(tmp_path / "t")
    assert files["sets"] == ["best.toml"] and (tmp_path / "t" / "best.toml").is_file()
    html = (tmp_path / "t" / "tune.html").read_text()
    assert "<p>Files: best.toml (load with <code>--params FILE</code>).</p>" in html
    titles = dict(figures)
    assert titles["importances_speed.png"][0] == ("", "parameter importances for speed (fANOVA)"), titles
    assert all(left == "" for name, axes in figures for left, _ in axes[:1]), figures
