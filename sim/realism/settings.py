"""Realism settings: one frozen parameter dataclass per part of a real robot, and their composite.

Every field is declared with epso.params.param, so ``--param realism.K=V``, a scenario's
``realism:`` block and a sweep's ``realism`` dimension are all checked by the one validator
(epso.params.with_overrides). Keys are unique across the parts (the composite is flattened).
All zeros (``Realism()``) is a perfect robot: the trial then takes today's code path exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from epso.params import flat_dict, param


@dataclass(frozen=True)
class RangefinderNoise:
    """Rangefinder errors (IR-SIM's lidar model plus dropouts): Gaussian range noise whose σ grows
    with range, missing returns, spurious max-range returns, quantisation, angular fan jitter."""

    range_sigma_m: float = param(0.0, 0.0, 1.0)
    """σ of the range noise at zero range (m)."""
    range_sigma_per_m: float = param(0.0, 0.0, 0.2)
    """σ growth per metre of range: σ(d) = range_sigma_m + range_sigma_per_m * d."""
    dropout: float = param(0.0, 0.0, 0.5)
    """Probability that a return is lost (reads nothing within range)."""
    spurious: float = param(0.0, 0.0, 0.5)
    """Probability that a ray reads a spurious return at maximum range."""
    quantum_m: float = param(0.0, 0.0, 0.5)
    """Range resolution (m); 0 = continuous."""
    jitter_deg: float = param(0.0, 0.0, 10.0)
    """σ of each ray's angular jitter (deg): applied as the range error it causes on a flat surface."""

    @property
    def active(self) -> bool:
        """True when any error is switched on (else the exact readings pass untouched)."""
        return any(getattr(self, f.name) > 0 for f in fields(self))


@dataclass(frozen=True)
class LidarSettings:
    """A localisation scanner on the chassis (what amcl matches against the map): a full circle of
    ``lidar_rays`` MuJoCo rangefinders of ``lidar_range_m``, with the rangefinder noise above.
    The avoidance keeps its own fan; 0 rays = no scanner (amcl then uses the fan)."""

    lidar_rays: int = param(0, 0, 360)
    lidar_range_m: float = param(30.0, 1.0, 100.0)


@dataclass(frozen=True)
class OdometrySettings:
    """Wheel encoders read from the MuJoCo wheel joints, and the calibration the robot believes in."""

    encoder_ticks: int = param(0, 0, 1_000_000)
    """Encoder counts per wheel revolution; 0 = exact angles."""
    encoder_sigma_rad: float = param(0.0, 0.0, 0.1)
    """σ of white noise on each tick's wheel-angle increment (rad)."""
    radius_error: float = param(0.0, 0.0, 0.2)
    """σ of the per-robot, per-wheel relative wheel-radius calibration error (drawn per trial)."""
    track_error: float = param(0.0, 0.0, 0.2)
    """σ of the per-robot relative track calibration error (drawn per trial)."""


@dataclass(frozen=True)
class GyroSettings:
    """A MuJoCo gyro sensor on the chassis: bias (drawn per robot and trial) and white noise."""

    gyro: bool = param(False)
    """Fit the chassis gyro (needed by the ekf; odometry uses it for yaw when present)."""
    gyro_bias_sigma: float = param(0.0, 0.0, 0.1)
    """σ of the constant bias drawn per robot (rad/s)."""
    gyro_noise: float = param(0.0, 0.0, 0.5)
    """σ of the white noise of each reading (rad/s)."""


@dataclass(frozen=True)
class ActuationSettings:
    """What stands between the wheel command and the wheel: latency, acceleration and motor limits."""

    latency_ticks: int = param(0, 0, 25)
    """Control ticks a command waits before it reaches the motors."""
    max_wheel_accel: float = param(0.0, 0.0, 1000.0)
    """Largest change of the commanded wheel rate per second (rad/s²); 0 = unlimited."""
    torque_speed: float = param(0.0, 0.0, 1.0)
    """Motor torque-speed droop: at the no-load rate the available torque falls by this fraction."""


@dataclass(frozen=True)
class VariationSettings:
    """Per-trial variation drawn from the trial seed: floor friction and payload."""

    friction_lo: float = param(1.0, 0.05, 2.0)
    """Tyre-floor friction is drawn uniformly from [friction_lo, friction_hi] (1.0 = today's)."""
    friction_hi: float = param(1.0, 0.05, 2.0)
    payload_kg: float = param(0.0, 0.0, 200.0)
    """Largest payload added to the chassis; each robot's is uniform in [0, payload_kg]."""
    payload_com_m: float = param(0.0, 0.0, 0.3)
    """Largest horizontal offset of the payload's centre of mass (m)."""
    patches: int = param(0, 0, 100)
    """Number of low-friction floor patches (spills, dust, tape), placed uniformly in the world."""
    patch_size_lo: float = param(1.0, 0.1, 20.0)
    """Patch side lengths (m) are drawn uniformly from [patch_size_lo, patch_size_hi], per axis."""
    patch_size_hi: float = param(2.0, 0.1, 20.0)
    patch_friction_lo: float = param(0.05, 0.01, 2.0)
    """Each patch's tyre friction is drawn uniformly from [patch_friction_lo, patch_friction_hi]."""
    patch_friction_hi: float = param(0.15, 0.01, 2.0)

    @property
    def active(self) -> bool:
        """True when the model is varied at all (else it is left as built)."""
        return self.friction_lo != 1.0 or self.friction_hi != 1.0 or self.payload_kg > 0 or self.patches > 0


@dataclass(frozen=True)
class Realism:
    """All realism parts together (the ``realism`` parameters of a trial)."""

    rangefinder: RangefinderNoise = field(default_factory=RangefinderNoise)
    lidar: LidarSettings = field(default_factory=LidarSettings)
    odometry: OdometrySettings = field(default_factory=OdometrySettings)
    imu: GyroSettings = field(default_factory=GyroSettings)
    actuation: ActuationSettings = field(default_factory=ActuationSettings)
    variation: VariationSettings = field(default_factory=VariationSettings)

    @property
    def perfect(self) -> bool:
        """True when nothing differs from today's perfect robot."""
        return self == Realism()

    def to_dict(self) -> dict[str, object]:
        """Flat key -> value (what the result's parameters record)."""
        return flat_dict(self)
