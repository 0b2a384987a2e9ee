"""Model-based policies, pure numpy: IDM, FollowerStopper and PI with saturation; a rule-based highway driver;
a constant and a random acceleration (the trivial baselines)."""

from controllers.constant import ConstantAccel, ConstantSpeed
from controllers.follower_stopper import FollowerStopper, FollowerStopperParams
from controllers.highway_rules import HighwayRules, HighwayRulesParams
from controllers.idm import IDMController, IDMParams, equilibrium_speed, idm_accel
from controllers.pi_saturation import PISaturation, PISaturationParams
from controllers.policy import PerAgent, Policy
from controllers.random_accel import RandomAccel

__all__ = [
    "ConstantAccel",
    "ConstantSpeed",
    "FollowerStopper",
    "FollowerStopperParams",
    "HighwayRules",
    "HighwayRulesParams",
    "IDMController",
    "IDMParams",
    "PISaturation",
    "PISaturationParams",
    "PerAgent",
    "Policy",
    "RandomAccel",
    "equilibrium_speed",
    "idm_accel",
]
