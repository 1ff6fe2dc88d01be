"""Realism (issue 24): presets and their checks, the ray-noise model, determinism, the perfect path
unchanged, estimator drift ordering, and actors that robots stop for but never push."""

from __future__ import annotations

import json

import numpy as np
import pytest

from epso.errors import ParameterError, ScenarioError
from epso.scenario import scenario_from_dict
from sim.realism import PRESETS, realism_settings
from sim.realism.sensors import noisy_rays
from sim.scene.build import build_scene
from sim.trial import run_settings, run_trial
from sim.trial.observer import NullObserver

EASY = {
    "name": "easy",
    "world": {"width": 20, "height": 20},
    "obstacles": [{"kind": "box", "name": "shelf", "min": [8, 7], "max": [12, 13]}],
    "robots": [{"name": "r1", "start": [3, 10], "goal": [17, 10]}],
}
AISLE = {  # a 1.5 m aisle between two shelves with a person standing in it
    "name": "aisle",
    "world": {"width": 24, "height": 8},
    "obstacles": [{"kind": "box", "name": "south", "min": [4, 1], "max": [20, 3.25]},
                  {"kind": "box", "name": "north", "min": [4, 4.75], "max": [20, 7]}],
    "robots": [{"name": "r1", "start": [2, 4], "goal": [22, 4]}],
    "actors": [{"name": "alice", "kind": "person", "path": [[12, 4]]}],
}


def _json(result) -> str:
    d = result.to_dict()
    for k in ("wall_time_s", "planning_time_s", "setup_time_s"):
        d.pop(k, None)
    return json.dumps(d)


def test_presets_and_overrides_are_checked() -> None:
    assert PRESETS.names() == ("none", "nominal", "double", "harsh")
    assert realism_settings("none").perfect
    s = realism_settings("nominal", {"range_sigma_m": 0.1})
    assert s.rangefinder.range_sigma_m == 0.1 and s.imu.gyro
    with pytest.raises(ParameterError, match="realism.range_sigma_m: must be between"):
        realism_settings("none", {"range_sigma_m": -1})
    with pytest.raises(ParameterError, match="realism: must be one of"):
        realism_settings("fancy")


def test_ray_noise_matches_sigma_on_real_rays() -> None:
    """σ measured on 3000 real MuJoCo readings (the aisle robot's fan) within 10 % of the setting."""
    scene = build_scene(scenario_from_dict(AISLE))
    exact = scene.index.ray_distances(scene.make_data())
    s = realism_settings("none", {"range_sigma_m": 0.05})
    rng = np.random.default_rng(0)
    err = []
    for _ in range(200):
        meas = noisy_rays(exact, s.rangefinder, scene.index.ray_range, rng)
        both = (exact >= 0) & (meas >= 0)
        err.append((meas - exact)[both])
    err = np.concatenate(err)
    assert len(err) >= 1000
    assert abs(err.std() / 0.05 - 1) < 0.1 and abs(err.mean()) < 0.01


def test_perfect_realism_is_todays_trial() -> None:
    sc = scenario_from_dict(EASY)
    assert _json(run_trial(sc, "epso-safe", 0, settings=run_settings(realism="none", localisation="truth"))) == _json(
        run_trial(sc, "epso-safe", 0))


@pytest.mark.parametrize(("preset", "localisation"), [("harsh", "ekf"), ("nominal", "amcl"), ("double", "odometry"),
                                                     ("none", "ekf")])
def test_same_seed_same_result_under_realism(preset: str, localisation: str) -> None:
    sc = scenario_from_dict(EASY)
    settings = run_settings(realism=preset, localisation=localisation, time_limit_s=8)
    a = run_trial(sc, "epso-safe", 0, settings=settings)
    b = run_trial(sc, "epso-safe", 0, settings=settings)
    assert _json(a) == _json(b)
    nav = a.robots[0].navigation
    assert nav["localisation_rms_m"] > 0 and a.parameters["realism"]["preset"] == preset


CROSSING = {  # a robot down a 20 m hall, a social-force person and an orca person crossing its way
    "name": "crossing",
    "world": {"width": 20, "height": 12},
    "robots": [{"name": "r1", "start": [2, 6], "goal": [18, 6]}],
    "actors": [{"name": "alice", "kind": "person", "behaviour": "social-force", "path": [[8, 1.5], [8, 10.5]]},
               {"name": "bob", "kind": "person", "behaviour": "orca", "path": [[12, 10.5], [12, 1.5]]}],
}


def test_same_seed_same_result_with_moving_actors() -> None:
    """Social-force and orca people crossing a nominal robot's way (ekf): one seed, one result, actors
    included; another seed draws another floor and payload."""
    sc = scenario_from_dict(CROSSING)
    settings = run_settings(realism="nominal", localisation="ekf", time_limit_s=12)
    path = [np.array([[2, 6], [18, 6]], float)]
    a, b, c = (run_trial(sc, "straight", s, settings=settings, plan=path) for s in (0, 0, 1))
    assert _json(a) == _json(b)
    assert a.parameters["realism"]["drawn"] != c.parameters["realism"]["drawn"] and _json(a) != _json(c)
    moved = [np.ptp(np.array(x["trajectory"]), axis=0).max() for x in a.to_dict()["actors"]]
    assert min(moved) > 3, moved  # both people walked


@pytest.mark.parametrize("mode", ["yield", "orca"])
def test_person_in_aisle_stops_the_robot_never_pushed(mode: str) -> None:
    """Under orca too: ORCA knows only the map and the fleet, so the rays' safety stop halts it short of
    the person (before it did, orca touched her: 1 actor contact)."""
    sc = scenario_from_dict(AISLE)
    r = run_trial(sc, "straight", 0, settings=run_settings(stuck_time_s=5, avoidance=mode),
                  plan=[np.array([[2, 4], [22, 4]], float)])
    robot = r.robots[0]
    assert robot.navigation["actor_contacts"] == 0 and robot.status == "stuck"
    assert "safety stop" in robot.reason
    assert not robot.reached and robot.final_position[0] < 12 - 0.3 - 0.35
    assert robot.navigation["min_ttc_actors_s"] < 30


def test_trial_table_shows_the_localisation_error_of_a_realism_trial() -> None:
    """The trial command's table gains each robot's localisation RMS/max and actor contacts under realism
    (the numbers of its navigation block); the perfect robot's table has no such rows."""
    from sim.trial import results_table

    sc, path = scenario_from_dict(AISLE), [np.array([[2, 4], [22, 4]], float)]
    real = run_trial(sc, "straight", 0, settings=run_settings(realism="nominal", localisation="ekf", time_limit_s=4),
                     plan=path)
    nav = real.robots[0].navigation
    rows = dict(line.rsplit(None, 1) for line in results_table([real]).splitlines()[1:])
    rows = {k.strip(): v for k, v in rows.items()}
    assert rows["r1 localisation rms/max (m)"] == f"{nav['localisation_rms_m']:.2f}/{nav['localisation_max_m']:.2f}"
    assert rows["r1 actor contacts"] == "0" and nav["localisation_max_m"] > 0
    plain = scenario_from_dict({k: v for k, v in AISLE.items() if k != "actors"})
    table = results_table([run_trial(plain, "straight", 0, settings=run_settings(time_limit_s=4), plan=path)])
    assert "localisation" not in table and "actor contacts" not in table


def test_actor_paths_are_validated() -> None:
    bad = dict(AISLE, actors=[{"name": "bob", "kind": "forklift", "path": [[2, 4], [12, 2]]}])
    with pytest.raises(ScenarioError, match=r"actors\[0\]\.path\[1\]"):
        scenario_from_dict(bad)


@pytest.fixture(scope="module")
def nominal_runs() -> dict:
    """thesis-env1 epso-safe seed 0 at the nominal preset, one full trial per estimator (the long run)."""
    return {loc: run_trial("thesis-env1", "epso-safe", 0, settings=run_settings(realism="nominal", localisation=loc))
            for loc in ("odometry", "ekf", "amcl")}


def _rms(result) -> float:
    return float(np.mean([x.navigation["localisation_rms_m"] for x in result.robots]))


@pytest.mark.slow
def test_nominal_ekf_succeeds_with_small_localisation_error(nominal_runs: dict) -> None:
    r = nominal_runs["ekf"]
    assert r.status == "success"
    for robot in r.robots:
        nav = robot.navigation
        assert 0 < nav["localisation_rms_m"] <= nav["localisation_max_m"] < 0.5
        assert robot.spl > 0.8 and nav["actor_contacts"] == 0


@pytest.mark.slow
def test_drift_ordering_odometry_worse_than_ekf_and_amcl(nominal_runs: dict) -> None:
    """Calibration errors (nominal): dead reckoning drifts more than the gyro-fused ekf, and amcl
    (scanner against the map) less than dead reckoning, over the whole ~95 s run."""
    rms = {k: _rms(v) for k, v in nominal_runs.items()}
    assert rms["odometry"] > rms["ekf"] and rms["amcl"] < rms["odometry"], rms


def test_forklift_driving_into_a_parked_robot_counts_an_actor_contact() -> None:
    """A blind forklift (waypoints, 2 m/s) running into the back of a robot driving ahead of it at
    1 m/s: an actor contact, counted apart from shelf and robot contacts."""
    sc = scenario_from_dict({
        "name": "forklift", "world": {"width": 20, "height": 10},
        "robots": [{"name": "r1", "start": [8, 5], "goal": [18, 5]}],
        "actors": [{"name": "lift", "kind": "forklift", "path": [[3, 5], [18, 5]], "loop": False}],
    })
    r = run_trial(sc, "straight", 0, settings=run_settings(time_limit_s=8, avoidance="none"),
                  plan=[np.array([[8, 5], [18, 5]], float)])
    robot = r.robots[0]
    assert robot.navigation["actor_contacts"] >= 1
    assert robot.shelf_contacts == 0 and robot.robot_contacts == 0
    assert robot.navigation["min_ttc_actors_s"] == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["yield", "orca"])
def test_people_and_forklift_in_the_main_aisle(mode: str) -> None:
    """thesis-env1 with two people crossing the main aisle and a looping forklift runs under yield
    and orca; the actors move, their contacts and the time near people are measured."""
    from epso.paths import MODELS_DIR

    r = run_trial(MODELS_DIR / "realism" / "thesis-env1-people.yaml", "epso-safe", 0,
                  settings=run_settings(avoidance=mode))
    assert r.status in ("success", "stuck", "collision", "timeout")
    assert r.parameters["realism"]["actors"] == ["alice", "bob", "lift"]
    nav = [x.navigation for x in r.robots]
    assert all(n["actor_contacts"] >= 0 for n in nav)
    assert min(n["min_ttc_actors_s"] for n in nav) < 30  # somebody was on a collision course


PASSING = {  # a person walks past a robot driving the other way, 0.9 m beside its line, then leaves the hall
    "name": "passing", "world": {"width": 20, "height": 12},
    "robots": [{"name": "r1", "start": [2, 6], "goal": [18, 6]}],
    "actors": [{"name": "alice", "kind": "person", "path": [[18, 6.9], [2, 6.9], [3, 10]]}],
}


class _PersonTrack(NullObserver):
    """Each tick's true robot position and the person's mocap position, read from MuJoCo's data."""

    def __init__(self) -> None:
        self.robot: list[np.ndarray] = []
        self.person: list[np.ndarray] = []
        self.data = None

    def on_attach(self, backend) -> None:
        self.data = backend.data

    def on_step(self, step, t, positions, quaternions, metrics) -> None:
        self.robot.append(positions[0, :2].copy())
        self.person.append(self.data.mocap_pos[0, :2].copy())


def test_time_near_a_person_is_taken_where_the_person_was_at_each_tick() -> None:
    """near_person_s counts the ticks with a surface gap under 0.5 m between the robot and the person where
    both were at that tick (measured here from MuJoCo's mocap body); it was taken against where the person
    ended, which for this person (leaving the hall) read 0 s."""
    sc = scenario_from_dict(PASSING)
    obs = _PersonTrack()
    r = run_trial(sc, "straight", 0, settings=run_settings(time_limit_s=25),
                  plan=[np.array([[2, 6], [18, 6]], float)], observer=obs)
    robot, person = np.array(obs.robot), np.array(obs.person)
    reach = 0.3 + sc.robot.radius
    dt = 1.0 / r.parameters["trial"]["control_rate_hz"]
    expected = float((np.hypot(*(robot - person).T) - reach < 0.5).sum() * dt)
    nav = r.robots[0].navigation
    assert expected > 0.3 and abs(nav["near_person_s"] - expected) <= dt + 1e-9, (nav["near_person_s"], expected)
    assert np.hypot(*(robot - person[-1]).T).min() - reach > 0.5  # where she ended: never near the robot
    assert nav["actor_contacts"] == 0


def test_robustness_verdict_from_results() -> None:
    """Cells, rankings and the verdict from result dicts shaped as the store holds them."""
    from sim.report.robustness import kendall, robustness_cells, section_lines, verdict

    class T:  # a stored trial's two fields the section reads
        def __init__(self, planner: str, preset: str, ok: bool, actors: int = 0) -> None:
            nav = {"localisation_rms_m": 0.1, "actor_contacts": 0}
            self.result = {"planner": planner, "status": "success" if ok else "stuck",
                           "makespan_s": 90.0 if ok else None,
                           "robots": [{"shelf_contacts": 0, "robot_contacts": 0, "navigation": nav}],
                           "parameters": {"realism": {"preset": preset, "actors": ["a"] * actors}}}

    trials = [T(p, lv, ok) for lv in ("none", "nominal") for p, ok in (("a", True), ("b", True), ("b", False),
                                                                        ("c", False)) for _ in range(10)]
    cells = robustness_cells(trials)
    v = verdict(cells)
    assert v.rankings["none"] == ["a", "b"] and v.verdict == "supported" and v.taus["nominal"] == 1.0
    assert v.kept == (1, 1)  # 10/10 against 10/20 successes: apart beyond the Wilson intervals (c never succeeds)
    few = verdict(robustness_cells(trials[::10]))
    assert few.verdict == "inconclusive" and few.kept == (0, 0)  # one trial per planner: nothing is apart
    assert kendall(["a", "b", "c"], ["c", "b", "a"]) == -1.0
    assert any("Verdict: **supported**" in line for line in section_lines(cells, None))


def _ray_box_distance(origin: np.ndarray, direction: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Exact 2-D distance along each ray (N, 2) to the nearest box (B, 4: xmin, ymin, xmax, ymax) it hits."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / direction
        t1 = (boxes[None, :, :2] - origin[:, None, :]) * inv[:, None, :]
        t2 = (boxes[None, :, 2:] - origin[:, None, :]) * inv[:, None, :]
    near = np.nanmax(np.minimum(t1, t2), axis=2)
    far = np.nanmin(np.maximum(t1, t2), axis=2)
    hit = (far >= near) & (near > 0)
    return np.where(hit, near, np.inf).min(axis=1)


@pytest.mark.parametrize(("sigma_m", "sigma_per_m", "within_m"), [(0.05, 0.0, 4.8), (0.02, 0.02, 4.5)])
def test_recorded_ray_noise_matches_sigma(tmp_path, sigma_m: float, sigma_per_m: float, within_m: float) -> None:
    """The rays a recording shows are the measured ones: their lengths against exact ray-box
    distances through the aisle have the configured σ within 10 % (≥ 1000 rays), also when σ grows
    with range (σ = a + b·d: the errors divided by σ(d) have unit spread; rays read within
    ``within_m`` of the 5 m range, where a reading past the range would be dropped)."""
    from rerun.chunk import RrdReader

    from sim.recording import TrialRecorder

    sc = scenario_from_dict({k: v for k, v in AISLE.items() if k != "actors"})
    path = tmp_path / "noisy.rrd"
    noise = {"range_sigma_m": sigma_m, "range_sigma_per_m": sigma_per_m}
    run_trial(sc, "straight", 0, settings=run_settings(time_limit_s=15, realism_params=noise),
              plan=[np.array([[2, 4], [22, 4]], float)], observer=TrialRecorder(path))
    origins, vectors = [], []
    for chunk in RrdReader(path).store().stream():
        batch = chunk.to_record_batch()
        if chunk.entity_path != "/world/r1/rays" or "Arrows3D:vectors" not in batch.schema.names:
            continue
        for name, out in (("Arrows3D:origins", origins), ("Arrows3D:vectors", vectors)):
            col = batch.column(name)
            out.append(np.asarray(col.flatten().flatten().to_numpy(zero_copy_only=False)).reshape(-1, 3))
    o, v = np.concatenate(origins), np.concatenate(vectors)
    measured = np.hypot(v[:, 0], v[:, 1])
    exact = _ray_box_distance(o[:, :2], v[:, :2] / measured[:, None], np.array(
        [[*b.min, *b.max] for b in sc.all_obstacles], dtype=float))
    near = np.isfinite(exact) & (exact < within_m)
    z = ((measured - exact) / (sigma_m + sigma_per_m * exact))[near]
    assert len(z) >= 1000
    assert abs(z.std() - 1) < 0.1 and abs(z.mean()) < 0.2, (len(z), z.std(), z.mean())
    if sigma_per_m:  # the spread grows with range: far rays' errors are wider than near rays'
        d, e = exact[near], (measured - exact)[near]
        assert e[d > 3].std() > 1.5 * e[d < 1.5].std()


def test_recording_shows_the_estimate_and_the_actors(tmp_path) -> None:
    from rerun.chunk import RrdReader

    from sim.recording import TrialRecorder

    path = tmp_path / "actors.rrd"
    run_trial(scenario_from_dict(AISLE), "straight", 0,
              settings=run_settings(time_limit_s=4, realism="nominal", localisation="ekf"),
              plan=[np.array([[2, 4], [22, 4]], float)], observer=TrialRecorder(path))
    entities = {c.entity_path for c in RrdReader(path).store().stream()}
    assert {"/world/r1/estimate", "/world/r1/estimate/heading", "/world/actors/alice"} <= entities


def test_generated_warehouse_takes_people_and_forklifts_and_keeps_its_floor() -> None:
    from epso.generate import generate

    plain, busy = generate("warehouse", 5), generate("warehouse", 5, people=3, forklifts=2)
    assert plain.obstacles == busy.obstacles and plain.robots == busy.robots and not plain.actors
    assert [a.kind for a in busy.actors] == ["person"] * 3 + ["forklift"] * 2
    assert "people" not in plain.description and "people=3" in busy.description


OPEN = {"name": "open", "world": {"width": 20, "height": 20}, "obstacles": [],
        "robots": [{"name": "r1", "start": [2, 10], "goal": [10, 18]}]}
PATCHES = {"patches": 2, "patch_size_lo": 4.0, "patch_size_hi": 6.0}


def test_robot_turning_on_a_low_friction_patch_slips() -> None:
    """Seed 14 draws a patch (μ ≈ 0.14) over the path's corner: wheel odometry departs from the truth there."""
    sc = scenario_from_dict(OPEN)
    path = [np.array([[2, 10], [10, 10], [10, 18]], float)]
    kw = {"realism": "none", "localisation": "odometry", "time_limit_s": 40}
    dry = run_trial(sc, "straight", 14, settings=run_settings(**kw), plan=path)
    wet = run_trial(sc, "straight", 14, settings=run_settings(realism_params=PATCHES, **kw), plan=path)
    patches = wet.parameters["realism"]["drawn"]["patches"]
    assert len(patches) == 2 and all(0.05 <= p[4] <= 0.15 for p in patches)
    assert any(p[0] < 10 < p[2] and p[1] < 10 < p[3] for p in patches)  # the corner is on a patch
    assert "patches" not in dry.parameters["realism"].get("drawn", {})
    e_dry, e_wet = (r.robots[0].navigation["localisation_max_m"] for r in (dry, wet))
    assert e_dry < 0.25 and e_wet > 2.5 * e_dry  # measured 0.167 m vs 0.604 m
    assert wet.parameters["realism"]["drawn"]["friction"] == 1.0


def test_floor_patches_set_the_friction_under_each_wheel() -> None:
    """The wheel geoms outrank the floor and take the friction of the patch under them, the floor's elsewhere."""
    import mujoco

    from sim.realism.variation import FloorPatches, apply_variation, wheel_geoms
    sc = scenario_from_dict(OPEN)
    scene = build_scene(sc)
    v = realism_settings("none", {"patches": 1}).variation
    drawn = apply_variation(scene.model, scene.index, v, np.random.default_rng(0), sc.world)
    data = scene.make_data()
    mujoco.mj_forward(scene.model, data)
    wheels = wheel_geoms(scene.model, scene.index)
    assert len(wheels) == 2 and all(scene.model.geom_priority[g] > scene.model.geom_priority[scene.index.floor_geom]
                                    for g in wheels)
    fp = FloorPatches(scene.model, scene.index, {"friction": 0.9, "patches": [[0, 0, 20, 10.0, 0.1]]})
    fp.update(data)  # the robot stands on y = 10, its wheels at y = 10 ± track/2: one on the patch
    assert fp.on_patch.tolist().count(True) == 1
    assert sorted(scene.model.geom_friction[wheels, 0].round(6).tolist()) == [0.1, 0.9]
    assert len(drawn["patches"]) == 1


WALK = {"name": "walk", "world": {"width": 20, "height": 12}, "obstacles": [],
        "robots": [{"name": "r1", "start": [2, 6], "goal": [18, 6]}],
        "actors": [{"name": "alice", "kind": "person", "path": [[10, 1.5], [10, 3.5]]},
                   {"name": "fork", "kind": "forklift", "path": [[4, 9.5], [16, 9.5]]}]}


def _colour_pixels(png, rgb) -> int:
    import matplotlib.image as mpimg
    img = (mpimg.imread(png)[..., :3] * 255).round()
    return int((np.abs(img - np.array(rgb)).max(axis=2) <= 3).sum())


def test_trial_figure_draws_the_estimate_and_the_actors(tmp_path) -> None:
    """The --plot PNG of a realism trial with actors has pixels in the person's and the forklift's colours,
    and the result JSON keeps the actors' paths and the estimate through a write/read round trip."""
    from epso.palette import ACTOR_RGB, PERSON_RGB
    from sim.trial.result import load_result, write_result
    from sim.viz.trial_figure import PATCH_COLOR, plot_trial, tracks_from_result
    sc = scenario_from_dict(WALK)
    r = run_trial(sc, "straight", 0,
                  settings=run_settings(realism="nominal", localisation="ekf", time_limit_s=6,
                                        realism_params={"patches": 2}),
                  plan=[np.array([[2, 6], [18, 6]], float)])
    back = load_result(write_result(r, tmp_path / "result.json")).to_dict()
    assert [a["name"] for a in back["actors"]] == ["alice", "fork"]
    fork = np.array(back["actors"][1]["trajectory"])
    assert len(fork) > 5 and fork[-1, 0] - fork[0, 0] > 3  # it drove along y = 9.5
    track = tracks_from_result(back, sc)[0]
    assert len(track.estimate) > 5 and np.abs(track.estimate - track.driven[: len(track.estimate)]).max() < 1.0
    png = plot_trial(back, sc, tmp_path / "trial.png")
    patch_rgb = tuple(int(PATCH_COLOR[i:i + 2], 16) for i in (1, 3, 5))
    assert _colour_pixels(png, PERSON_RGB) > 50 and _colour_pixels(png, ACTOR_RGB) > 200
    assert _colour_pixels(png, patch_rgb) > 500  # the two floor patches
    plain = back | {"actors": None, "parameters": {}}
    png = plot_trial(plain, sc, tmp_path / "plain.png")
    assert _colour_pixels(png, ACTOR_RGB) == 0 and _colour_pixels(png, patch_rgb) == 0


def test_scenario_dump_writes_actors_and_realism_back() -> None:
    """dump_scenario keeps the realism block and every actor (kinds, behaviours, bodies): equal on reload."""
    from dataclasses import replace

    from epso.scenario import load_scenario, parse_scenario
    from epso.scenario.dump import dump_scenario
    custom = {"name": "cart", "kind": "custom", "path": [[4, 2.5], [16, 2.5]], "speed": 0.8, "size": [1.0, 0.6],
              "loop": False, "pause_s": 2.0}
    sc = scenario_from_dict(dict(WALK, realism={"preset": "nominal", "localisation": "ekf", "patches": 3},
                                 actors=[*WALK["actors"], custom,
                                         {"name": "bob", "kind": "person", "path": [[6, 8], [14, 8]],
                                          "behaviour": "social-force", "speed": 0.9, "radius": 0.25}]))
    text = dump_scenario(sc)
    back = parse_scenario(text)
    assert replace(back, source=None) == replace(sc, source=None)
    assert back.realism == {"preset": "nominal", "localisation": "ekf", "patches": 3}
    assert [a.body for a in back.actors] == [a.body for a in sc.actors] and back.actors[2].body.length == 1.0
    assert "actors:\n  - {name: alice, kind: person" in text
    for name in ("thesis-env1-people", "thesis-env1-crowd"):
        s = load_scenario(f"models/realism/{name}.yaml")
        assert replace(parse_scenario(dump_scenario(s)), source=None) == replace(s, source=None)


class _TrackingErrors(NullObserver):
    """Keeps each step's reported tracking error and true position."""

    def __init__(self) -> None:
        self.error: list[np.ndarray] = []
        self.xy: list[np.ndarray] = []

    def on_step(self, step, t, positions, quaternions, metrics) -> None:
        self.error.append(metrics["tracking_error"].copy())
        self.xy.append(positions[:, :2].copy())


def test_tracking_error_is_taken_on_the_true_pose() -> None:
    """Dead reckoning with 2 % wheel-radius errors (seed 1) drifts 7.6 m off a straight path while the
    tracker keeps its estimate within 5 cm of it: the reported tracking error is the truth's distance to
    the path at every tick, and the estimate's is kept apart in the navigation block."""
    obs = _TrackingErrors()
    r = run_trial(scenario_from_dict(dict(OPEN, robots=[{"name": "r1", "start": [2, 10], "goal": [18, 10]}])),
                  "straight", 1,
                  settings=run_settings(realism="none", localisation="odometry", realism_params={"radius_error": 0.02},
                                        time_limit_s=30),
                  plan=[np.array([[2, 10], [18, 10]], float)], observer=obs)
    xy = np.array(obs.xy)[:, 0]
    truth = np.hypot(np.clip(xy[:, 0], 2, 18) - xy[:, 0], xy[:, 1] - 10)  # distance to the segment
    assert np.abs(np.array(obs.error)[:, 0] - truth).max() < 1e-9
    robot, nav = r.robots[0], r.robots[0].navigation
    assert robot.tracking_error_max_m == pytest.approx(truth.max(), abs=1e-9)
    assert robot.tracking_error_rms_m == pytest.approx(np.sqrt(np.mean(truth ** 2)), abs=1e-9)
    assert robot.tracking_error_max_m > 5.0 and nav["localisation_max_m"] > 5.0  # measured 7.08 and 7.58 m
    assert 0 < nav["estimate_tracking_error_max_m"] < 0.1  # measured 0.050 m
    assert nav["estimate_tracking_error_rms_m"] < nav["estimate_tracking_error_max_m"]
