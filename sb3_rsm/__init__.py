"""sb3-rsm: efficient episodic policy-gradient estimators for Stable-Baselines3."""

__version__ = "0.1.0"
