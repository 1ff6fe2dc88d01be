"""Named realism levels (``--realism none|nominal|double|harsh``) behind a Registry.

``nominal`` is a good warehouse AMR (rangefinders of ~2 cm + 0.5 %/m, a 72-ray 30 m localisation
scanner, 4096-count encoders with 0.2 % per-wheel radius and 1 % track calibration error, a MEMS
gyro whose bias was calibrated at power-on, two ticks of latency, payload up to 20 kg on a
slightly varying floor); ``double`` doubles every error of nominal; ``harsh`` is
a cheap robot on a dusty, slippery floor. ``none`` is the perfect robot of every older result.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from epso.params import with_overrides
from epso.registry import Registry
from sim.realism.settings import Realism

PRESETS: Registry[dict[str, Any]] = Registry("realism")
"""Preset name -> flat overrides of Realism()."""

PRESETS.register("none", {})
NOMINAL: dict[str, Any] = {
    "range_sigma_m": 0.02, "range_sigma_per_m": 0.005, "dropout": 0.01, "spurious": 0.002, "quantum_m": 0.001,
    "jitter_deg": 0.1, "lidar_rays": 72, "lidar_range_m": 30.0,
    "encoder_ticks": 4096, "encoder_sigma_rad": 0.001, "radius_error": 0.002, "track_error": 0.01,
    "gyro": True, "gyro_bias_sigma": 0.0001, "gyro_noise": 0.001,
    "latency_ticks": 2, "max_wheel_accel": 40.0, "torque_speed": 0.3,
    "friction_lo": 0.7, "friction_hi": 1.0, "payload_kg": 20.0, "payload_com_m": 0.05,
}
PRESETS.register("nominal", NOMINAL)
PRESETS.register("double", {
    **{k: (2 * v if isinstance(v, float) and k not in ("friction_lo", "friction_hi", "torque_speed") else v)
       for k, v in NOMINAL.items()},
    "encoder_ticks": 2048, "latency_ticks": 4, "lidar_rays": 72, "lidar_range_m": 30.0, "friction_lo": 0.5,
    "torque_speed": 0.5,
})
PRESETS.register("harsh", {
    "range_sigma_m": 0.05, "range_sigma_per_m": 0.02, "dropout": 0.05, "spurious": 0.01, "quantum_m": 0.01,
    "jitter_deg": 0.5, "lidar_rays": 36, "lidar_range_m": 20.0,
    "encoder_ticks": 1024, "encoder_sigma_rad": 0.003, "radius_error": 0.005, "track_error": 0.03,
    "gyro": True, "gyro_bias_sigma": 0.001, "gyro_noise": 0.01,
    "latency_ticks": 4, "max_wheel_accel": 20.0, "torque_speed": 0.5,
    "friction_lo": 0.4, "friction_hi": 1.0, "payload_kg": 60.0, "payload_com_m": 0.1,
})


def realism_settings(preset: str = "none", overrides: Mapping[str, Any] | None = None,
                     prefix: str = "realism.") -> Realism:
    """The preset's Realism with flat ``overrides`` applied (ParameterError naming ``realism.K``)."""
    base = with_overrides(Realism(), PRESETS.get(preset), prefix)
    return with_overrides(base, dict(overrides or {}), prefix)


__all__ = ["PRESETS", "realism_settings"]
