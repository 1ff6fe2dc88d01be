"""Pose estimators behind one small interface (``--localisation truth|odometry|ekf|amcl``).

``ESTIMATORS.get(name)(EstimatorContext)`` builds one for a trial; ``update(Measurements)``
returns the fleet's pose estimate each tick (sim.estimation.base).
"""

from sim.estimation.base import ESTIMATORS, Estimator, EstimatorContext, Measurements

__all__ = ["ESTIMATORS", "Estimator", "EstimatorContext", "Measurements"]
