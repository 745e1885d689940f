"""sb3-rsm: efficient episodic policy-gradient estimators (Lawrence 2009) for Stable-Baselines3."""

from sb3_rsm.common.episodic import EpisodicPolicyGradient
from sb3_rsm.common.policies import ConstantPolicy, LinearPolicy, MlpPolicy
from sb3_rsm.natural import NaturalPG
from sb3_rsm.reinforce import REINFORCE
from sb3_rsm.rsm import RSM

__version__ = "0.1.0"

#: lower-case algorithm names (as rl-zoo3 uses them) to classes
ALGOS: dict[str, type[EpisodicPolicyGradient]] = {"reinforce": REINFORCE, "rsm": RSM, "natural_pg": NaturalPG}

__all__ = ["ALGOS", "REINFORCE", "RSM", "ConstantPolicy", "EpisodicPolicyGradient", "LinearPolicy", "MlpPolicy", "NaturalPG"]
