from sb3_rsm.natural.natural_pg import NaturalPG

__all__ = ["NaturalPG"]
