"""`astrocpg reproduce --quick`: every paper claim it checks holds, the report shows each
figure, a second run reuses the finished parts, a missing part is rerun alone."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import pytest

from astrocpg.cli import main
from astrocpg.experiments.reproduce import PARTS, _fig7_unavailable

#: Figures whose claims the quick run must check (Fig. 7 where ROS is installed), besides
#: the newer experiments' (gaits, steering, approach) where this version has them.
FIGURES = {"Fig. 2C", "Fig. 3", "Fig. 4", "Fig. 5", "Fig. 6", "Energy", "Fig. 7"}


@pytest.fixture(scope="module")
def quick(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("reproduce")
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    return out


def test_every_checked_claim_holds(quick: Path) -> None:
    claims = json.loads((quick / "claims.json").read_text())
    assert all(set(c) == {"figure", "claim", "measured", "holds"} for c in claims)
    assert FIGURES <= {c["figure"] for c in claims}
    for part in PARTS:
        assert any(c["figure"] == part.figure for c in claims), part.name
    failing = [(c["figure"], c["measured"]) for c in claims if c["holds"] is False]
    assert not failing, failing
    unchecked = [c for c in claims if c["holds"] is None]
    # Only a part this machine cannot run may go unchecked (Fig. 7 without ROS), with the reason.
    missing = [p for p in PARTS if p.unavailable()]
    assert sorted(c["figure"] for c in unchecked) == sorted(p.figure for p in missing), unchecked
    assert all(c["measured"].startswith("not run:") for c in unchecked)
    if _fig7_unavailable():
        assert any("ROS" in c["measured"] for c in unchecked if c["figure"] == "Fig. 7")
    assert len([c for c in claims if c["holds"]]) >= 13


def test_report_embeds_each_figure_and_the_claims(quick: Path) -> None:
    page = (quick / "report.html").read_text()
    summary = json.loads((quick / "summary.json").read_text())
    images = [im for p in summary["parts"] for im in p["images"]]
    assert len(images) >= 4  # Fig. 3, 4, 5, 6 (and Fig. 7 with ROS)
    assert page.count('<img src="data:image/png;base64,') == len(images)
    # One self-contained page: nothing is fetched from anywhere.
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert 'id="claims-table"' in page
    for c in json.loads((quick / "claims.json").read_text()):
        assert c["claim"].split(",")[0].replace("'", "&#x27;") in page
    for section in ("parameters", "seeds", "versions", "machine", "times"):
        assert f'id="{section}"' in page
    md = (quick / "report.md").read_text()
    links = re.findall(r"\]\(([^)]+\.png)\)", md)
    assert len(links) == len(images) and all((quick / f).is_file() for f in links)
    assert "| figure | claim (the paper's words) | measured | holds |" in md


def test_second_run_reuses_and_a_missing_part_reruns_alone(quick: Path, tmp_path: Path) -> None:
    out = tmp_path / "again"
    shutil.copytree(quick, out)
    (out / "parts" / "fig3" / "part.json").unlink()
    assert main(["reproduce", "--quick", "--out", str(out)]) == 0
    status = {p["name"]: p["status"] for p in json.loads((out / "summary.json").read_text())["parts"]}
    expected = {p.name: "not run" if p.unavailable() else "reused" for p in PARTS}
    expected["fig3"] = "ran"
    assert status == expected


def test_bad_input_exits_2_before_any_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "never"
    assert main(["reproduce", "--out", str(out), "--workers", "0"]) == 2
    assert main(["reproduce", "--out", str(out), "--parts", "fig3,fig99"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "--workers" in err[0] and "fig99" in err[1]
    assert not out.exists()
