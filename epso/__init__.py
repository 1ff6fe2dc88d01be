"""epso: multi-robot path planning (MPSO, EPSO, epso-safe) without any physics dependency."""

__version__ = "0.1.0"
