"""Real robots instead of perfect ones: noisy rangefinders, encoders and gyro, actuation limits,
per-trial floor and payload variation (settings: frozen parameter dataclasses; presets none,
nominal, double, harsh in a Registry), and the per-trial runtime the trial loop calls
(sim.realism.runtime). ``none`` with ``truth`` localisation and no actors builds nothing: the
trial is today's, byte for byte."""

from sim.realism.presets import PRESETS, realism_settings
from sim.realism.settings import Realism

__all__ = ["PRESETS", "Realism", "realism_settings"]
