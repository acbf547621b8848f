"""cpr_sim: continuum parallel robots.

An energy-based reference model of their statics, stability and
singularities (:mod:`cpr_sim.energy`), detailed MuJoCo and Exudyn models
generated from the same parameter file (:mod:`cpr_sim.mujoco`,
:mod:`cpr_sim.exudyn`), quasi-static motor ramps (:mod:`cpr_sim.ramps`) and
cross-model validation reports.
"""

from .chains import ChainStiffness, chain_stiffness, leg_stiffnesses
from .params import DEFAULT_ROBOT_NAME, ParameterError, RobotParams, load_robot, robot_names, robot_to_toml

__all__ = [
    "DEFAULT_ROBOT_NAME",
    "ParameterError",
    "RobotParams",
    "load_robot",
    "robot_names",
    "robot_to_toml",
    "ChainStiffness",
    "chain_stiffness",
    "leg_stiffnesses",
]
__version__ = "0.1.0"
