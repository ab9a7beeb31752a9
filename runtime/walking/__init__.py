"""Walking: footstep plans, ZMP references, preview control, swing feet and leg IK."""

from runtime.walking.reference import LegReference, LegReferenceProvider, Support

__all__ = ["LegReference", "LegReferenceProvider", "Support"]
