"""Machine kinematics: cartesian (XY), polar (XC), redundant (XYC). One small interface."""

from ._base import Kinematics, polar_angles, rotate
from .cartesian import Cartesian
from .path import relative_path
from .polar import Polar
from .redundant import OBJECTIVES, RedundancyResult, Redundant, resolve_redundancy

__all__ = [
    "Cartesian",
    "Kinematics",
    "OBJECTIVES",
    "Polar",
    "RedundancyResult",
    "Redundant",
    "KINEMATICS",
    "kinematics_for",
    "polar_angles",
    "relative_path",
    "resolve_redundancy",
    "rotate",
]

#: The kinematics class of every name in ``postproc.vocabulary.KINEMATICS``.
KINEMATICS = {kind.name: kind for kind in (Cartesian, Polar, Redundant)}


def kinematics_for(name: str) -> Kinematics:
    """The kinematics named ``cartesian``, ``polar`` or ``redundant``."""
    try:
        return KINEMATICS[name]()
    except KeyError:
        raise ValueError(f"kinematics must be one of {', '.join(KINEMATICS)}; got {name!r}") from None
