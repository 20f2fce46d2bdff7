"""Published robot URDFs from registry packages (the ``[robots]`` extra), by short name.

A URDF is given in an experiment or on the command line as a path, or as
``<distribution>:<path inside its data>``, e.g.
``example-robot-data:panda_description/urdf/panda.urdf``: the file of an installed Python
distribution (example-robot-data ships its robots under ``share/example-robot-data/robots``
of its cmeel prefix). :data:`ROBOTS` names the arms the shipped experiments use.
"""

from __future__ import annotations

import importlib.metadata
from dataclasses import dataclass, field
from pathlib import Path

from tdcim_cosim.errors import UserError
from tdcim_cosim.paths import in_folder

PACKAGE_DATA = {"example-robot-data": "cmeel.prefix/share/example-robot-data/robots"}
"""Distribution -> folder (relative to its install location) its URDF paths start in."""


@dataclass(frozen=True)
class Robot:
    """A published arm: where its URDF is and the chain the experiments use.

    Attributes
    ----------
    urdf : str
        ``<distribution>:<path>``
    base, tip : str
        link names
    locked : dict of str to float
        joints held (the gripper's fingers) [m or rad]
    source : str
        where the URDF's figures come from
    """

    urdf: str
    base: str
    tip: str
    locked: dict[str, float] = field(default_factory=dict)
    source: str = ""


ROBOTS: dict[str, Robot] = {
    "ur5": Robot("example-robot-data:ur_description/urdf/ur5_robot.urdf", "base_link",
                 "tool0", source="Universal Robots UR5 (ros-industrial ur_description, "
                 "via example-robot-data)"),
    "panda": Robot("example-robot-data:panda_description/urdf/panda.urdf", "panda_link0",
                   "panda_hand", {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0},
                   source="Franka Emika Panda (franka_ros panda_description, via "
                   "example-robot-data)"),
}


def resolve_urdf(spec: str | Path, base_dir: Path | None = None) -> Path:
    """The URDF file of a path or of ``<distribution>:<path>``.

    Raises
    ------
    UserError
        the distribution is not installed (says which extra installs it) or the file is
        missing
    """
    text = str(spec)
    dist, sep, inner = text.partition(":")
    if sep and dist in PACKAGE_DATA:
        try:
            location = importlib.metadata.distribution(dist).locate_file(PACKAGE_DATA[dist])
        except importlib.metadata.PackageNotFoundError:
            raise UserError(f"URDF {text!r}: the package {dist!r} is not installed "
                            "(pip install -e '.[robots]')") from None
        path = Path(str(location)) / inner
    else:
        path = in_folder(text, Path.cwd() if base_dir is None else base_dir)
    if not path.is_file():
        raise UserError(f"URDF {text!r}: no such file {str(path)!r}")
    return path.resolve()
