"""The ``navigation`` block of a realism trial's robots: localisation error of the estimate, contacts
with actors, time-to-collision with actors and time near people, from what the trial's
sim.realism.runtime.Reality recorded (formulas: sim.trial.nav_metrics). Kept in sim.trial so that
sim.realism never imports the trial package that drives it."""

from __future__ import annotations

from typing import Any

import numpy as np

import sim.trial.nav_metrics as nm
from sim.trial.metrics import decimate, tracking_errors


def realism_navigation(real: Any) -> list[dict[str, Any]]:
    """Per robot: the estimator, localisation RMS/max/final, the tracker's cross-track on the estimate
    (RMS/max; the robot's ``tracking_error_*`` are on the true pose), actor contacts, min TTC with actors and time
    near people (the standard metrics every trial has, SPL, jerk and TTC against robots, are
    sim.trial.standard_metrics' and sit beside this block)."""
    ix = real.ix
    truth = np.array(real.truth).reshape(-1, ix.n_robots, 3)
    estimate = np.array(real.estimate).reshape(truth.shape)
    loc = nm.localisation_error(truth, estimate)
    cross = np.array(real.estimate_cross).reshape(-1, ix.n_robots)
    est_rms, est_max = tracking_errors(cross)
    R, dt, radius = ix.n_robots, real.dt, ix.geometry.radius
    ttc_a, near, contacts = np.full(R, nm.TTC_HORIZON_S), np.zeros(R), np.zeros(R, int)
    actors = real.actors
    if actors is not None:
        ap = actors.trajectory()
        pos = truth[: len(ap), :, :2]
        ttc_a = nm.min_ttc(pos, nm.velocities(pos, dt), ap, nm.velocities(ap, dt), radius + actors.reach, same=False)
        gaps = np.array([actors.gaps(p, t) for t, p in enumerate(pos)]).reshape(len(pos), R, -1)
        near = nm.time_near(gaps[..., actors.person], dt)
        contacts = actors.contacts
    return [{
        "localisation": real.cfg.localisation,
        "localisation_rms_m": round(float(loc["rms_m"][i]), 6),
        "localisation_max_m": round(float(loc["max_m"][i]), 6),
        "localisation_final_m": round(float(loc["final_m"][i]), 6),
        "estimate_tracking_error_rms_m": round(float(est_rms[i]), 6),
        "estimate_tracking_error_max_m": round(float(est_max[i]), 6),
        "actor_contacts": int(contacts[i]),
        "min_ttc_actors_s": round(float(ttc_a[i]), 6),
        "near_person_s": round(float(near[i]), 6),
        "estimate": [[x, y] for x, y in decimate(estimate[:, i, :2])],
    } for i in range(R)]


def actor_tracks(real: Any) -> tuple[dict[str, Any], ...] | None:
    """Each actor's name, kind and decimated path (the result's ``actors``); None without actors."""
    actors = real.actors
    if actors is None:
        return None
    ap = actors.trajectory()
    return tuple({"name": a.name, "kind": a.kind, "trajectory": [[x, y] for x, y in decimate(ap[:, k])]}
                 for k, a in enumerate(actors.specs))
