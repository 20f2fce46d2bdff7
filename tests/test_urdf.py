"""tdcim_cosim.experiment.urdf: chains read from URDFs, fixed joints merged, and the one-line error
of each URDF that is not a serial arm."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from tdcim_cosim.experiment.urdf import URDFError, read_chain

INERTIAL = ('<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" '
            'iyz="0" izz="0.1"/></inertial>')


def _link(name: str, inertial: str = INERTIAL) -> str:
    return f'<link name="{name}">{inertial}</link>'


def _joint(name: str, parent: str, child: str, kind: str = "revolute", extra: str = "") -> str:
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="0 0 0.5"/><axis xyz="0 0 1"/>{extra}'
            "</joint>")


def _urdf(tmp_path: Path, *parts: str) -> Path:
    path = tmp_path / "robot.urdf"
    path.write_text('<robot name="r">' + "".join(parts) + "</robot>", encoding="utf-8")
    return path


TWO_LINKS = (_link("base", ""), _link("a"), _joint("j1", "base", "a"))

BAD = {
    "branch": ((*TWO_LINKS, _link("b"), _link("c"), _joint("j2", "a", "b"),
                _joint("j3", "a", "c")), None,
               "not a serial chain: link 'a' branches into ['b', 'c']"),
    "branch-off-chain": ((*TWO_LINKS, _link("b"), _link("c"), _joint("j2", "a", "b"),
                          _joint("j3", "a", "c")), "b",
                         "link 'a' branches; joint 'j3' (revolute) to link 'c' is off the "
                         "chain"),
    "floating": ((_link("base", ""), _link("a"), _joint("j1", "base", "a", "floating")), None,
                 "joint 'j1' is floating: only revolute, continuous, prismatic and fixed"),
    "planar": ((_link("base", ""), _link("a"), _joint("j1", "base", "a", "planar")), None,
               "joint 'j1' is planar"),
    "mimic": ((*TWO_LINKS, _link("b"),
               _joint("j2", "a", "b", extra='<mimic joint="j1"/>')), None,
              "joint 'j2' has <mimic>: mimic joints are not supported"),
    "no-inertial": ((_link("base", ""), _link("a", ""), _joint("j1", "base", "a")), None,
                    "link 'a' (moved by joint 'j1') has no <inertial>"),
    "not-positive-definite": (
        (_link("base", ""), _link("a", '<inertial><mass value="1"/><inertia ixx="0.1" '
                              'ixy="0.2" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>'),
         _joint("j1", "base", "a")), None, "link 'a' <inertial>: inertia not positive definite"),
    "triangle": ((_link("base", ""), _link("a", '<inertial><mass value="1"/><inertia '
                                          'ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" '
                                          'izz="0.5"/></inertial>'),
                  _joint("j1", "base", "a")), None, "violates the triangle inequality"),
    "negative-mass": ((_link("base", ""), _link("a", '<inertial><mass value="-1"/>'
                                               "</inertial>"), _joint("j1", "base", "a")),
                      None, "mass -1.0 must be >= 0"),
    "unknown-link": ((_link("base", ""), _joint("j1", "base", "nowhere")), None,
                     "joint 'j1' names link 'nowhere', which is not defined"),
    "two-roots": ((_link("base", ""), _link("other", ""), _link("a"),
                   _joint("j1", "base", "a")), None, "the links do not form one tree"),
    "only-fixed": ((_link("base", ""), _link("a"), _joint("j1", "base", "a", "fixed")), None,
                   "no moving joint between base 'base' and tip 'a'"),
}


@pytest.mark.parametrize("case", sorted(BAD), ids=sorted(BAD))
def test_bad_urdf_gives_one_line_error(tmp_path: Path, case: str) -> None:
    parts, tip, message = BAD[case]
    path = _urdf(tmp_path, *parts)
    with pytest.raises(URDFError) as err:
        read_chain(path, tip=tip)
    text = str(err.value)
    assert "\n" not in text and text.startswith(str(path))
    assert message in text


def test_not_a_file_and_not_urdf(tmp_path: Path) -> None:
    with pytest.raises(URDFError, match="cannot read the URDF"):
        read_chain(tmp_path / "missing.urdf")
    (tmp_path / "x.urdf").write_text("<sdf/>", encoding="utf-8")
    with pytest.raises(URDFError, match="expected a <robot> root element"):
        read_chain(tmp_path / "x.urdf")


def test_missing_mesh_is_not_an_error_and_fixed_links_merge(tmp_path: Path) -> None:
    mesh = '<visual><geometry><mesh filename="package://gone/part.stl"/></geometry></visual>'
    heavy = ('<inertial><origin xyz="0.2 0 0"/><mass value="3"/><inertia ixx="0.01" ixy="0" '
             'ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>')
    path = _urdf(tmp_path, _link("base", mesh), f'<link name="a">{INERTIAL}{mesh}</link>',
                 _joint("j1", "base", "a"), _link("tool", heavy),
                 _joint("f", "a", "tool", "fixed"))
    chain = read_chain(path)
    assert chain.n == 1 and chain.tip == "tool"
    body = chain.joints[0].body
    assert body.mass == 4.0
    # the tool's centre of mass is 0.5 m above joint 1 and 0.2 m out: merged com
    assert_allclose(body.com, [0.15, 0.0, 0.375])
    # about z: 0.1 + 0.01 + 3 * 0.2^2 (tool) + shift of both to the merged centre
    izz = 0.1 + 0.01 + 1 * 0.15**2 + 3 * 0.05**2
    assert_allclose(body.inertia[2, 2], izz)
    assert_allclose(chain.tip_frame.p, [0.0, 0.0, 0.5])
    assert np.all(np.linalg.eigvalsh(body.inertia) > 0)
