from sb3_rsm.rsm.rsm import RSM

__all__ = ["RSM"]
