"""Pieces shared by every sb3-rsm algorithm: the episodic base class, policies, buffer and step rules."""
