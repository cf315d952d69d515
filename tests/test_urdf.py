"""The URDF generated from the MJCF: valid (check_urdf), shipped up to date, and its
kinematics agree with MuJoCo's at every foot."""

from __future__ import annotations

import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest

from astrocpg.robot import JOINT_NAMES, LEG_NAMES, MJCF_PATH
from astrocpg.robot.urdf import URDF_PATH, foot_link, generate_urdf, urdf_forward_kinematics


@pytest.fixture(scope="module")
def urdf() -> str:
    return generate_urdf()


def test_the_shipped_urdf_is_what_the_mjcf_generates(urdf):
    assert URDF_PATH.read_text() == urdf, (
        "src/astrocpg/robot/hexapod.urdf is stale: regenerate it with "
        "`astrocpg ros urdf --out src/astrocpg/robot/hexapod.urdf`")


def test_check_urdf_accepts_it(tmp_path, urdf):
    exe = shutil.which("check_urdf")
    assert exe, "check_urdf not found: run `bash scripts/setup_ros.sh .venv` (Debian's liburdfdom-tools)"
    f = tmp_path / "hexapod.urdf"
    f.write_text(urdf)
    out = subprocess.run([exe, str(f)], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "Successfully Parsed XML" in out.stdout
    assert "root Link: base_link has 7 child(ren)" in out.stdout  # the torso and six coxae
    assert "child(7):  torso" in out.stdout or "  torso\n" in out.stdout
    for leg in LEG_NAMES:
        assert foot_link(leg) in out.stdout


def test_joints_limits_and_masses_are_the_mjcf_ones(urdf):
    model = mujoco.MjModel.from_xml_path(str(MJCF_PATH))
    root = ET.fromstring(urdf)
    joints = {j.get("name"): j for j in root.findall("joint") if j.get("type") == "revolute"}
    assert sorted(joints) == sorted(JOINT_NAMES)
    for name in JOINT_NAMES:
        j, mj = joints[name], model.joint(name)
        lim = j.find("limit")
        assert float(lim.get("lower")) == pytest.approx(mj.range[0])
        assert float(lim.get("upper")) == pytest.approx(mj.range[1])
        assert float(lim.get("effort")) == pytest.approx(1.2)
        axis = [float(v) for v in j.find("axis").get("xyz").split()]
        np.testing.assert_allclose(axis, mj.axis, atol=1e-12)
    total = sum(float(m.get("value")) for m in root.iter("mass"))
    robot_mass = float(model.body_subtreemass[model.joint("root").bodyid[0]])
    assert total == pytest.approx(robot_mass, rel=1e-6)


def _mujoco_feet(model, data, q: np.ndarray) -> dict[str, np.ndarray]:
    """Foot centres in the torso frame, from MuJoCo at joint angles q (JOINT_NAMES order)."""
    for name, v in zip(JOINT_NAMES, q):
        data.qpos[model.joint(name).qposadr[0]] = v
    mujoco.mj_kinematics(model, data)
    torso = model.joint("root").bodyid[0]
    r, p = data.xmat[torso].reshape(3, 3), data.xpos[torso]
    return {leg: r.T @ (data.site(f"{leg}_foot_site").xpos - p) for leg in LEG_NAMES}


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_urdf_feet_agree_with_mujoco_at_random_joint_angles(urdf, seed):
    model = mujoco.MjModel.from_xml_path(str(MJCF_PATH))
    data = mujoco.MjData(model)
    rng = np.random.default_rng(seed)
    lo, hi = model.jnt_range[[model.joint(n).id for n in JOINT_NAMES]].T
    worst = 0.0
    for _ in range(50):
        q = rng.uniform(lo, hi)
        # a random torso pose too: the feet are compared in the torso's frame
        data.qpos[:3] = rng.uniform(-1, 1, 3)
        quat = rng.normal(size=4)
        data.qpos[3:7] = quat / np.linalg.norm(quat)
        mj = _mujoco_feet(model, data, q)
        poses = urdf_forward_kinematics(urdf, dict(zip(JOINT_NAMES, q)))
        for leg in LEG_NAMES:
            err = float(np.linalg.norm(poses[foot_link(leg)][:3, 3] - mj[leg]))
            worst = max(worst, err)
    assert worst < 1e-3, f"worst foot disagreement {worst * 1e3:.4f} mm"
    assert worst < 1e-9  # in fact the same numbers, up to rounding of the printed origins


def test_the_feet_move_the_documented_way(urdf):
    """Signs as in docs/robot.md: coxa positive swings the foot forward (+x), tibia
    positive lifts it (+z), on both sides."""
    zero = urdf_forward_kinematics(urdf, {})
    for leg in LEG_NAMES:
        f0 = zero[foot_link(leg)][:3, 3]
        fwd = urdf_forward_kinematics(urdf, {f"{leg}_coxa": 0.3})[foot_link(leg)][:3, 3]
        up = urdf_forward_kinematics(urdf, {f"{leg}_tibia": 0.3})[foot_link(leg)][:3, 3]
        assert fwd[0] > f0[0] + 0.01, leg
        assert up[2] > f0[2] + 0.01, leg


@pytest.mark.parametrize("where, why", [("afile/x.urdf", "is not a folder"), ("adir", "is not a file name"),
                                        ("", "is not a file name")])
def test_ros_urdf_to_an_impossible_file_is_one_line(tmp_path, capsys, where, why):
    """`astrocpg ros urdf --out` under a file, or at a folder: one line naming --out, exit 2, nothing written."""
    from astrocpg.cli import main

    (tmp_path / "afile").write_text("")
    (tmp_path / "adir").mkdir()
    before = sorted(tmp_path.rglob("*"))
    target = str(tmp_path / where) if where else ""
    assert main(["ros", "urdf", "--out", target]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and f"--out = {target!r}" in lines[0] and why in lines[0], lines
    assert sorted(tmp_path.rglob("*")) == before


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full (a device every write to fails)")
def test_ros_urdf_that_cannot_be_written_is_one_line(capsys):
    """A write that fails after the checks (a full device) is one line naming --out, exit 2, no traceback."""
    from astrocpg.cli import main

    assert main(["ros", "urdf", "--out", "/dev/full"]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "--out = '/dev/full' could not be written" in lines[0], lines
    assert "[urdf] wrote" not in captured.out


def test_ros_urdf_says_when_it_replaced_a_file(tmp_path, capsys, urdf):
    """Into a new file: no note; into the same file again: the note every command gives for a replaced result."""
    from astrocpg.cli import main

    f = tmp_path / "sub" / "hexapod.urdf"
    assert main(["ros", "urdf", "--out", str(f)]) == 0
    assert "note:" not in capsys.readouterr().err
    f.write_text("an older robot")
    assert main(["ros", "urdf", "--out", str(f)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"note: {str(f)!r} held an earlier file: this run's URDF replaced it"], err
    assert f.read_text() == urdf
    assert sorted(p.name for p in f.parent.iterdir()) == ["hexapod.urdf"]  # no temporary file left
