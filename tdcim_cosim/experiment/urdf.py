"""Read a serial chain from a URDF file: the table the SerialArm FMU is generated from.

:func:`read_chain` walks the URDF's tree from a base link to a tip link and returns a
:class:`Chain`: one :class:`ChainJoint` per moving joint (revolute, continuous = revolute
without limits, prismatic), with the rigid body it moves. Every link fixed to a moving
body (fixed joints, and joints the user locks at a value) is merged into that body: its
mass, centre of mass and inertia are added with the parallel-axis theorem, and the frame
of the next joint is carried through the fixed transforms. Links fixed to the base are
ignored (they do not move). Geometry (meshes) is not read.

All frames follow the URDF: a joint's frame is its ``<origin>`` in the parent link's
frame, and the child link's frame is the joint frame after the joint's motion (rotation
by q about ``axis``, or translation by q along it). Body i's frame is the frame of the
child link of moving joint i. Units are SI (m, kg, kg.m2, rad).

Errors are :class:`tdcim_cosim.errors.UserError` with one line naming the file, the
link or joint and what was expected.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tdcim_cosim.errors import UserError

MOVING_TYPES = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic"}
"""URDF joint type -> kind of chain joint."""

INERTIA_TOLERANCE = 1e-12
"""Relative slack of the inertia checks (positive definite, triangle inequality)."""


class URDFError(UserError):
    """A URDF that cannot be turned into a serial chain; the message names the file."""


@dataclass(frozen=True)
class Transform:
    """A rigid transform: x_parent = R @ x_child + p.

    Attributes
    ----------
    R : ndarray, shape (3, 3)
        rotation [1]
    p : ndarray, shape (3,)
        translation [m]
    """

    R: np.ndarray
    p: np.ndarray

    @staticmethod
    def identity() -> Transform:
        """The identity transform."""
        return Transform(np.eye(3), np.zeros(3))

    def __matmul__(self, other: Transform) -> Transform:
        return Transform(self.R @ other.R, self.R @ other.p + self.p)


@dataclass(frozen=True)
class Body:
    """A rigid body in its own frame.

    Attributes
    ----------
    mass : float
        [kg]
    com : ndarray, shape (3,)
        centre of mass [m]
    inertia : ndarray, shape (3, 3)
        inertia about the centre of mass, in the body's axes [kg.m2]
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    @staticmethod
    def empty() -> Body:
        """No mass."""
        return Body(0.0, np.zeros(3), np.zeros((3, 3)))

    def merged(self, other: Body, where: Transform) -> Body:
        """This body with ``other`` (given in the frame ``where`` relative to this one)
        rigidly attached."""
        m = self.mass + other.mass
        if m == 0.0:
            return self
        c_other = where.R @ other.com + where.p
        com = (self.mass * self.com + other.mass * c_other) / m
        inertia = (self.inertia + parallel_axis(self.mass, self.com - com)
                   + where.R @ other.inertia @ where.R.T
                   + parallel_axis(other.mass, c_other - com))
        return Body(m, com, inertia)


def parallel_axis(mass: float, r: np.ndarray) -> np.ndarray:
    """Inertia [kg.m2] of a point mass [kg] at r [m] about the origin (the term the
    parallel-axis theorem adds)."""
    return mass * (float(r @ r) * np.eye(3) - np.outer(r, r))


@dataclass(frozen=True)
class ChainJoint:
    """A moving joint of the chain and the body it moves.

    Attributes
    ----------
    name : str
        URDF joint name
    kind : {'revolute', 'prismatic'}
    axis : ndarray, shape (3,)
        unit axis in the joint frame
    origin : Transform
        joint frame at q = 0 in the frame of the previous body (the base for joint 1)
    body : Body
        the child link with everything fixed to it, in the joint frame
    damping : float
        URDF ``<dynamics damping>`` [N.m.s/rad or N.s/m]
    friction : float
        URDF ``<dynamics friction>`` [N.m or N]
    lower, upper : float or None
        URDF position limits [rad or m]
    """

    name: str
    kind: str
    axis: np.ndarray
    origin: Transform
    body: Body
    damping: float = 0.0
    friction: float = 0.0
    lower: float | None = None
    upper: float | None = None


@dataclass(frozen=True)
class Chain:
    """A serial chain read from a URDF.

    Attributes
    ----------
    robot : str
        the URDF's robot name
    base, tip : str
        link names
    joints : list of ChainJoint
        moving joints from base to tip
    tip_frame : Transform
        the tip link's frame in the frame of the last body
    source : str
        the URDF file
    """

    robot: str
    base: str
    tip: str
    joints: list[ChainJoint]
    tip_frame: Transform
    source: str = ""
    locked: dict[str, float] = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of moving joints."""
        return len(self.joints)


# ------------------------------------------------------------------- parsing


def _floats(text: str | None, count: int, default: float, where: str) -> np.ndarray:
    if text is None:
        return np.full(count, default)
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        raise ValueError(f"{where}: expected {count} finite numbers, got {text!r}")
    return np.array(values)


def rpy_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw [rad] -> rotation Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _origin(element: ET.Element, where: str) -> Transform:
    origin = element.find("origin")
    if origin is None:
        return Transform.identity()
    xyz = _floats(origin.get("xyz"), 3, 0.0, f"{where} <origin xyz>")
    rpy = _floats(origin.get("rpy"), 3, 0.0, f"{where} <origin rpy>")
    return Transform(rpy_matrix(rpy), xyz)


def joint_motion(kind: str, axis: np.ndarray, q: float) -> Transform:
    """Transform of a joint's child frame in its joint frame at position q [rad or m]."""
    if kind == "prismatic":
        return Transform(np.eye(3), axis * q)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                  [-axis[1], axis[0], 0.0]])
    R = np.eye(3) + math.sin(q) * k + (1.0 - math.cos(q)) * (k @ k)
    return Transform(R, np.zeros(3))


@dataclass(frozen=True)
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    origin: Transform
    axis: np.ndarray
    damping: float
    friction: float
    lower: float | None
    upper: float | None
    mimic: bool


def _attribute(element: ET.Element | None, tag: str, key: str, where: str) -> str:
    sub = element.find(tag) if element is not None else None
    value = sub.get(key) if sub is not None else None
    if value is None:
        raise ValueError(f"{where}: missing <{tag} {key}=...>")
    return value


def _optional_float(element: ET.Element | None, key: str, where: str) -> float | None:
    value = element.get(key) if element is not None else None
    return None if value is None else float(_floats(value, 1, 0.0, f"{where} {key}")[0])


def _parse_joint(element: ET.Element) -> _Joint:
    name = element.get("name") or "?"
    where = f"joint {name!r}"
    kind = element.get("type")
    if kind in ("floating", "planar"):
        raise ValueError(f"{where} is {kind}: only revolute, continuous, prismatic and "
                         "fixed joints make a serial arm")
    if kind not in (*MOVING_TYPES, "fixed"):
        raise ValueError(f"{where}: unknown joint type {kind!r}")
    axis_element = element.find("axis")
    axis = (np.array([1.0, 0.0, 0.0]) if axis_element is None  # the URDF default
            else _floats(axis_element.get("xyz"), 3, 0.0, f"{where} <axis xyz>"))
    norm = float(np.linalg.norm(axis))
    if kind != "fixed" and not norm > 0.0:
        raise ValueError(f"{where}: <axis xyz> must not be zero")
    dynamics = element.find("dynamics")
    limit = element.find("limit") if kind != "continuous" else None
    return _Joint(name, kind, _attribute(element, "parent", "link", where),
                  _attribute(element, "child", "link", where), _origin(element, where),
                  axis / norm if norm > 0.0 else axis,
                  _optional_float(dynamics, "damping", where) or 0.0,
                  _optional_float(dynamics, "friction", where) or 0.0,
                  _optional_float(limit, "lower", where), _optional_float(limit, "upper", where),
                  element.find("mimic") is not None)


def _parse_inertial(link: ET.Element) -> Body | None:
    """The link's inertial in the link frame (None without ``<inertial>``)."""
    name = link.get("name")
    inertial = link.find("inertial")
    if inertial is None:
        return None
    where = f"link {name!r} <inertial>"
    mass = float(_floats(_attribute(inertial, "mass", "value", where), 1, 0.0, where)[0])
    tensor = inertial.find("inertia")
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    values = {k: float(_floats(tensor.get(k, "0") if tensor is not None else "0", 1, 0.0,
                               f"{where} {k}")[0]) for k in keys}
    inertia = np.array([[values["ixx"], values["ixy"], values["ixz"]],
                        [values["ixy"], values["iyy"], values["iyz"]],
                        [values["ixz"], values["iyz"], values["izz"]]])
    _check_inertia(mass, inertia, where)
    frame = _origin(inertial, where)
    return Body(mass, frame.p.copy(), frame.R @ inertia @ frame.R.T)


def _check_inertia(mass: float, inertia: np.ndarray, where: str) -> None:
    """Mass >= 0; for a massive body, principal moments > 0 obeying the triangle
    inequality (each at most the sum of the other two)."""
    if not mass >= 0.0:
        raise ValueError(f"{where}: mass {mass} must be >= 0")
    moments = np.linalg.eigvalsh(inertia)
    scale = max(float(np.abs(moments).max()), 1e-300)
    if mass == 0.0 and scale <= 1e-300:
        return
    if not moments[0] > INERTIA_TOLERANCE * scale:
        raise ValueError(f"{where}: inertia not positive definite (principal moments "
                         f"{', '.join(f'{m:.6g}' for m in moments)} kg.m2)")
    a, b, c = moments
    if c > a + b + INERTIA_TOLERANCE * scale:
        raise ValueError(f"{where}: inertia violates the triangle inequality (principal "
                         f"moments {a:.6g} + {b:.6g} < {c:.6g} kg.m2)")


# ------------------------------------------------------------------- the chain


@dataclass
class _Tree:
    links: dict[str, ET.Element]
    joints: dict[str, _Joint]
    parent_joint: dict[str, _Joint]
    child_joints: dict[str, list[_Joint]]


def _tree(root: ET.Element) -> _Tree:
    links = {link.get("name") or "?": link for link in root.findall("link")}
    joints = [_parse_joint(j) for j in root.findall("joint")]
    parent_joint: dict[str, _Joint] = {}
    children: dict[str, list[_Joint]] = {name: [] for name in links}
    for j in joints:
        for link in (j.parent, j.child):
            if link not in links:
                raise ValueError(f"joint {j.name!r} names link {link!r}, which is not "
                                 "defined")
        if j.child in parent_joint:
            raise ValueError(f"link {j.child!r} is the child of two joints "
                             f"({parent_joint[j.child].name!r}, {j.name!r})")
        parent_joint[j.child] = j
        children[j.parent].append(j)
    return _Tree(links, {j.name: j for j in joints}, parent_joint, children)


def _default_base(tree: _Tree) -> str:
    roots = sorted(name for name in tree.links if name not in tree.parent_joint)
    if len(roots) != 1:
        raise ValueError(f"the links do not form one tree: roots {roots}")
    return roots[0]


def _default_tip(tree: _Tree, base: str, locked: Mapping[str, float]) -> str:
    """The end of the chain below base (past the last moving joint, through fixed links
    up to a leaf or a fork); an error naming the link that branches."""
    link = base
    while True:
        moving = [j for j in _subtree_joints(tree, link) if j.type != "fixed"
                  and j.name not in locked]
        if not moving:  # on through fixed links while the chain does not branch
            while len(tree.child_joints[link]) == 1:
                link = tree.child_joints[link][0].child
            return link
        nexts = [j for j in tree.child_joints[link]
                 if any(m is j or _below(tree, m.parent, j.child) for m in moving)]
        if len(nexts) > 1:
            raise ValueError(f"not a serial chain: link {link!r} branches into "
                             f"{sorted(j.child for j in nexts)} (give the tip link)")
        link = nexts[0].child


def _subtree_joints(tree: _Tree, link: str) -> list[_Joint]:
    found, pending = [], [link]
    while pending:
        for j in tree.child_joints[pending.pop()]:
            found.append(j)
            pending.append(j.child)
    return found


def _below(tree: _Tree, link: str, ancestor: str) -> bool:
    while link != ancestor:
        if link not in tree.parent_joint:
            return False
        link = tree.parent_joint[link].parent
    return True


def _path(tree: _Tree, base: str, tip: str) -> list[_Joint]:
    for name, what in ((base, "base"), (tip, "tip")):
        if name not in tree.links:
            raise ValueError(f"{what} link {name!r} is not in the URDF (links: "
                             f"{', '.join(sorted(tree.links))})")
    path, link = [], tip
    while link != base:
        if link not in tree.parent_joint:
            raise ValueError(f"tip link {tip!r} is not below base link {base!r}")
        path.append(tree.parent_joint[link])
        link = path[-1].parent
    return path[::-1]


def _fixed_transform(j: _Joint, locked: Mapping[str, float]) -> Transform:
    if j.type == "fixed":
        return j.origin
    return j.origin @ joint_motion(MOVING_TYPES[j.type], j.axis, locked[j.name])


def _off_chain_mass(tree: _Tree, link: str, on_path: set[str],
                    locked: Mapping[str, float]) -> Body:
    """The link with every off-chain link fixed (or locked) below it, in its frame."""
    body = tree_body(tree, link)
    for j in tree.child_joints[link]:
        if j.child in on_path:
            continue
        if j.type != "fixed" and j.name not in locked:
            raise ValueError(f"not a serial chain: link {link!r} branches; joint {j.name!r} "
                             f"({j.type}) to link {j.child!r} is off the chain base -> tip "
                             "(lock it or choose another tip)")
        body = body.merged(_off_chain_mass(tree, j.child, on_path, locked),
                           _fixed_transform(j, locked))
    return body


def tree_body(tree: _Tree, link: str) -> Body:
    """A link's own inertial (no mass without ``<inertial>``)."""
    return _parse_inertial(tree.links[link]) or Body.empty()


def _chain(tree: _Tree, robot: str, base: str, tip: str, locked: Mapping[str, float]
           ) -> Chain:
    path = _path(tree, base, tip)
    for name in locked:
        if name not in tree.joints or tree.joints[name].type == "fixed":
            raise ValueError(f"locked joint {name!r} is not a moving joint of the URDF")
    on_path = {base, *(j.child for j in path)}
    joints: list[ChainJoint] = []
    frame = Transform.identity()  # current link in the current body's frame
    pending: _Joint | None = None
    body = Body.empty()

    def close() -> None:
        if pending is not None:
            joints.append(_chain_joint(tree, pending, frame_of_pending, body))

    frame_of_pending = Transform.identity()
    for j in path:
        if j.type != "fixed" and j.name not in locked:
            if j.mimic:
                raise ValueError(f"joint {j.name!r} has <mimic>: mimic joints are not "
                                 "supported (lock it or remove the mimic)")
            close()
            pending, frame_of_pending = j, frame @ j.origin
            frame, body = Transform.identity(), Body.empty()
        else:
            frame = frame @ _fixed_transform(j, locked)
        if pending is not None:
            body = body.merged(_off_chain_mass(tree, j.child, on_path, locked), frame)
    close()
    if not joints:
        raise ValueError(f"no moving joint between base {base!r} and tip {tip!r}")
    return Chain(robot, base, tip, joints, frame, locked=dict(locked))


def _chain_joint(tree: _Tree, j: _Joint, origin: Transform, body: Body) -> ChainJoint:
    if tree.links[j.child].find("inertial") is None and body.mass == 0.0:
        raise ValueError(f"link {j.child!r} (moved by joint {j.name!r}) has no <inertial> "
                         "and nothing with mass is fixed to it")
    return ChainJoint(j.name, MOVING_TYPES[j.type], j.axis, origin, body, j.damping,
                      j.friction, j.lower, j.upper)


def read_chain(path: str | Path, *, base: str | None = None, tip: str | None = None,
               locked: Mapping[str, float] | None = None) -> Chain:
    """The serial chain of a URDF from ``base`` to ``tip``.

    Parameters
    ----------
    path : path-like
        URDF file
    base, tip : str, optional
        link names; default the tree's root and the end of the chain below it
    locked : mapping of str to float, optional
        moving joints held at a fixed position [rad or m] (merged like fixed joints)

    Raises
    ------
    URDFError
        one line naming the file and what is wrong
    """
    path = Path(path)
    locked = dict(locked or {})
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise URDFError(f"{path}: cannot read the URDF: {err}") from None
    if root.tag != "robot":
        raise URDFError(f"{path}: expected a <robot> root element, got <{root.tag}>")
    try:
        tree = _tree(root)
        start = base or _default_base(tree)
        end = tip or _default_tip(tree, start, locked)
        chain = _chain(tree, root.get("name") or path.stem, start, end, locked)
    except ValueError as err:
        raise URDFError(f"{path}: {err}") from None
    return Chain(chain.robot, chain.base, chain.tip, chain.joints, chain.tip_frame,
                 source=str(path), locked=chain.locked)
