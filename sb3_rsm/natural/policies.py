from sb3_rsm.common.policies import ConstantPolicy, LinearPolicy, MlpPolicy

__all__ = ["ConstantPolicy", "LinearPolicy", "MlpPolicy"]
