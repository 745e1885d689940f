from sb3_rsm.reinforce.reinforce import REINFORCE

__all__ = ["REINFORCE"]
