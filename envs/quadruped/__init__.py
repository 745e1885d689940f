"""The quadruped locomotion task of Lawrence (2009), section 3.3 (``Quadruped0-v0`` .. ``Quadruped3-v0``)."""

from envs.quadruped.env import QuadrupedEnv

__all__ = ["QuadrupedEnv"]
