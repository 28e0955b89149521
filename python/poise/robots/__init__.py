"""Robots: robot files (robot.yaml + URDF [+ MJCF]) and the built-in ones.

    robot = poise.load_robot("pa45")     # a built-in name, a robot.yaml or its folder

`Pa45` / `Pa45Parameters` are the parametric generator of pa45's model files
(python -m poise.robots.pa45 writes them into robots/data).
"""
from .defaults import RobotQuantities, WalkingParameters
from .pa45_model import Pa45, Pa45Parameters
from .robot import Robot, load_robot
from .robot_file import FIELDS, RobotFileError, builtin_names, read_spec


def pa45() -> Robot:
    """The built-in pa45, loaded from its robot file like any robot."""
    return load_robot("pa45")


__all__ = ["FIELDS", "Pa45", "Pa45Parameters", "Robot", "RobotFileError", "RobotQuantities", "WalkingParameters",
           "builtin_names", "load_robot", "pa45", "read_spec"]
