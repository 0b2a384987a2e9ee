"""Model-based policies, pure numpy: IDM, FollowerStopper and PI with saturation."""

from controllers.follower_stopper import FollowerStopper, FollowerStopperParams
from controllers.idm import IDMController, IDMParams, equilibrium_speed, idm_accel
from controllers.pi_saturation import PISaturation, PISaturationParams
from controllers.policy import PerAgent, Policy

__all__ = [
    "FollowerStopper",
    "FollowerStopperParams",
    "IDMController",
    "IDMParams",
    "PISaturation",
    "PISaturationParams",
    "PerAgent",
    "Policy",
    "equilibrium_speed",
    "idm_accel",
]
