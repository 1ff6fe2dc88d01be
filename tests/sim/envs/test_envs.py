"""The Gymnasium and PettingZoo environments (sim.envs): the ecosystems' own checkers, determinism,
rewards and endings with real MuJoCo and the twin, and long random rollouts."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

import sim.envs  # noqa: E402  (registers epso-sim/Warehouse-v0)
from epso.errors import ParameterError  # noqa: E402

OPEN_FLOOR = """
name: open-floor
world: {width: 12, height: 12, walls: true}
obstacles: []
robots:
  - {name: robot1, start: [2, 6], goal: [9, 6], heading_deg: 0}
"""


def _go_to_goal(obs: np.ndarray | dict) -> np.ndarray:
    """A twist policy that turns towards the goal and drives at 1 m/s."""
    gx, gy = obs["goal"]
    return np.array([1.0 if abs(np.arctan2(gy, gx)) < 0.5 else 0.0, 2.0 * np.arctan2(gy, gx)])


@pytest.mark.filterwarnings("ignore:.*recommend using a symmetric and normalized space:UserWarning")
def test_check_env_thesis_env1_and_generated_floor() -> None:
    """gymnasium's checker passes; its advice to normalise the action Box is declined on purpose: actions
    are wheel speeds (or v, ω) in the robot's own limits, as docs/gymnasium.md says."""
    from gymnasium.utils.env_checker import check_env

    check_env(gym.make("epso-sim/Warehouse-v0").unwrapped, skip_render_check=True)
    check_env(gym.make("epso-sim/Warehouse-v0", family="warehouse", family_params={"robots": 3},  # render checked too
                       observation="flat", action="twist", dynamics="kinematic", render_mode="rgb_array",
                       render_width=64).unwrapped)


@pytest.mark.parametrize("robots", [3, 8])
def test_parallel_api(robots: int) -> None:
    from pettingzoo.test import parallel_api_test

    env = sim.envs.parallel_env(family="warehouse", family_params={"robots": robots}, dynamics="kinematic")
    assert len(env.possible_agents) == robots
    parallel_api_test(env, num_cycles=200)


@pytest.mark.parametrize("dynamics", ["mujoco", "kinematic"])
def test_same_seed_same_200_steps(dynamics: str) -> None:
    env = gym.make("epso-sim/Warehouse-v0", observation="flat", dynamics=dynamics)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=7)
        env.action_space.seed(3)
        seen = [obs]
        for _ in range(200):
            obs, *_ = env.step(env.action_space.sample())
            seen.append(obs)
        runs.append(np.array(seen))
    assert np.array_equal(runs[0], runs[1])
    assert np.ptp(runs[0][:, -2]) > 0.1  # the robot did move: the comparison sees a changing state


def test_parallel_env_same_seed_same_200_steps() -> None:
    """Every agent's observation repeats for 200 steps after a reset with the same seed (MuJoCo, 3 robots on a
    generated floor); and PettingZoo's own seed test passes (two envs, seeded action spaces)."""
    from pettingzoo.test import parallel_seed_test

    kw = {"family": "warehouse", "family_params": {"robots": 3}, "observation": "flat"}
    env = sim.envs.parallel_env(**kw)
    runs = []
    for _ in range(2):
        obs, _ = env.reset(seed=11)
        for i, a in enumerate(env.possible_agents):
            env.action_space(a).seed(i)
        seen = [np.stack([obs[a] for a in env.possible_agents])]
        for _ in range(200):
            acts = {a: env.action_space(a).sample() for a in env.agents}
            obs, *_ = env.step(acts)
            seen.append(np.stack([obs.get(a, np.full_like(seen[0][0], np.nan)) for a in env.possible_agents]))
        runs.append(np.array(seen))
    assert np.array_equal(runs[0], runs[1], equal_nan=True)
    assert np.nanmax(np.ptp(runs[0][:, :, -2], axis=0)) > 0.1  # someone moved
    parallel_seed_test(lambda: sim.envs.parallel_env(dynamics="kinematic", **kw), num_cycles=100)


def test_driving_to_the_goal_terminates_with_the_goal_reward(tmp_path) -> None:
    floor = tmp_path / "open-floor.yaml"
    floor.write_text(OPEN_FLOOR)
    env = gym.make("epso-sim/Warehouse-v0", scenario=str(floor), action="twist", reward={"goal": 50.0})
    obs, info = env.reset(seed=0)
    assert info["distance_m"] == pytest.approx(7.0)
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(_go_to_goal(obs))
        total, steps = total + r, steps + 1
        if term or trunc:
            break
    assert term and info["reached"] and not info["collision"]
    # progress sums to the distance covered (7 m less what is left), plus the goal and the time terms
    assert total == pytest.approx(7.0 - info["distance_m"] + 50.0 - 0.01 * steps, abs=1e-6)
    assert info["distance_m"] <= 0.5


def test_time_limit_truncates_and_does_not_terminate() -> None:
    """Standing still for the 1 s limit: truncated (not terminated) at the 25th 25 Hz step, in both envs, and
    every agent of the parallel env at once."""
    env = gym.make("epso-sim/Warehouse-v0", dynamics="kinematic", time_limit_s=1.0)
    env.reset(seed=0)
    ends = [env.step(np.zeros(2, np.float32))[2:4] for _ in range(25)]
    assert ends[:-1] == [(False, False)] * 24 and ends[-1] == (False, True)
    par = sim.envs.parallel_env(family="warehouse", family_params={"robots": 3}, dynamics="kinematic",
                                time_limit_s=1.0)
    par.reset(seed=0)
    for step in range(25):
        _, _, term, trunc, _ = par.step({a: np.zeros(2, np.float32) for a in par.agents})
        assert not any(term.values()) and all(trunc.values()) == (step == 24)
    assert par.agents == []


@pytest.mark.parametrize("dynamics", ["mujoco", "kinematic"])
def test_driving_into_the_wall_is_a_collision(tmp_path, dynamics: str) -> None:
    floor = tmp_path / "open-floor.yaml"
    floor.write_text(OPEN_FLOOR.replace("heading_deg: 0", "heading_deg: 180"))
    env = gym.make("epso-sim/Warehouse-v0", scenario=str(floor), action="twist", dynamics=dynamics)
    env.reset(seed=0)
    for _ in range(200):
        obs, r, term, trunc, info = env.step(np.array([1.0, 0.0]))  # straight back into the wall at x=0
        if term or trunc:
            break
    assert term and info["collision"] and not info["reached"]
    assert r < -9.0  # the collision term (-10) dominates


def test_bad_keywords_are_one_message() -> None:
    with pytest.raises(ParameterError, match="env.observation: must be one of dict, flat"):
        gym.make("epso-sim/Warehouse-v0", observation="image")
    with pytest.raises(ParameterError, match="env.reward.goal: must be a number"):
        gym.make("epso-sim/Warehouse-v0", reward={"goal": "lots"})
    with pytest.raises(ParameterError, match="env.speed: unknown environment parameter"):
        gym.make("epso-sim/Warehouse-v0", speed=2)


def test_options_pick_a_new_floor_each_episode() -> None:
    env = gym.make("epso-sim/Warehouse-v0", family="warehouse", family_params={"robots": 2}, planner="mpso")
    _, a = env.reset(seed=1, options={"floor_seed": 4})
    _, b = env.reset(seed=1, options={"floor_seed": 5})
    _, c = env.reset(seed=1, options={"floor_seed": 4})
    assert a["scenario"] == c["scenario"] == "warehouse-4" and b["scenario"] == "warehouse-5"
    assert a["distance_m"] == c["distance_m"] != b["distance_m"]


@pytest.mark.slow
@pytest.mark.parametrize("dynamics", ["mujoco", "kinematic"])
def test_random_rollout_10000_steps(dynamics: str) -> None:
    env = gym.make("epso-sim/Warehouse-v0", dynamics=dynamics)
    env.action_space.seed(0)
    obs, _ = env.reset(seed=0)
    episodes = 0
    for _ in range(10_000):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs) and np.isfinite(r)
        assert info["failure"] is None
        if term or trunc:
            episodes += 1
            obs, _ = env.reset()
    assert episodes >= 1


def test_the_docs_example_runs() -> None:
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[3] / "docs" / "gymnasium.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)
    assert len(blocks) == 4  # the rollout, rendering, the realism example and the vector env
    for code in blocks:
        exec(compile(code, "docs/gymnasium.md", "exec"), {})  # noqa: S102 (the page's own examples)


@pytest.mark.filterwarnings("ignore:.*recommend using a symmetric and normalized space:UserWarning")
def test_check_env_with_realism_and_ekf() -> None:
    """The checker passes with the pose estimate in the Dict; the flat Box carries it last."""
    from gymnasium.utils.env_checker import check_env

    env = gym.make("epso-sim/Warehouse-v0", realism="nominal", localisation="ekf").unwrapped
    assert set(env.observation_space.spaces) == {"ranges", "goal", "velocity", "pose_estimate"}
    check_env(env, skip_render_check=True)
    flat = gym.make("epso-sim/Warehouse-v0", realism="nominal", localisation="ekf", observation="flat")
    assert flat.observation_space.shape == (15 + 2 + 2 + 3,)


def test_realism_estimate_is_near_but_not_the_truth_and_repeats(tmp_path) -> None:
    """Under nominal realism with the EKF: the estimate is off the true pose by more than 0 and less than
    0.5 m for 200 steps, the ranges are the measured ones, and one seed gives the same observations twice."""
    floor = tmp_path / "facing-wall.yaml"
    floor.write_text(OPEN_FLOOR.replace("heading_deg: 0", "heading_deg: 180"))  # the wall 2 m ahead: rays hit
    env = gym.make("epso-sim/Warehouse-v0", scenario=str(floor), realism="nominal", localisation="ekf",
                   observation="flat", dynamics="kinematic")
    runs, errors, noisy = [], [], 0
    for _ in range(2):
        obs, _ = env.reset(seed=4)
        env.action_space.seed(2)
        fleet, seen = env.unwrapped.fleet, [obs]
        for _ in range(200):
            obs, *_ = env.step(env.action_space.sample())
            seen.append(obs)
            if len(runs) == 0:
                errors.append(float(np.hypot(*(obs[-3:-1] - fleet.obs.pose[0, :2]))))
                hit = fleet.obs.rays[0] >= 0
                noisy += int(not np.array_equal(fleet.seen.rays[0][hit], fleet.obs.rays[0][hit]))
        runs.append(np.array(seen))
    assert np.array_equal(runs[0], runs[1])
    assert min(errors) > 0.0 and max(errors) < 0.5
    assert noisy > 100  # the rangefinder readings are the noisy ones, not the exact rays


def test_default_env_has_no_estimate_and_exact_ranges() -> None:
    """Without realism nothing is sensed: the stages and the observation see the exact state."""
    env = gym.make("epso-sim/Warehouse-v0", dynamics="kinematic", realism="", localisation="")
    obs, _ = env.reset(seed=0)
    fleet = env.unwrapped.fleet
    assert fleet.stages.real is None and fleet.seen is fleet.obs and "pose_estimate" not in obs
    with pytest.raises(ParameterError, match="env.realism: "):
        gym.make("epso-sim/Warehouse-v0", realism="perfect")
    with pytest.raises(ParameterError, match="env.localisation: "):
        gym.make("epso-sim/Warehouse-v0", localisation="gps")


def test_parallel_api_with_realism() -> None:
    """PettingZoo's API test with every agent a real robot (odometry estimate in each observation)."""
    from pettingzoo.test import parallel_api_test

    env = sim.envs.parallel_env(family="warehouse", family_params={"robots": 3}, dynamics="kinematic",
                                realism="nominal", localisation="odometry")
    assert "pose_estimate" in env.observation_space(env.possible_agents[0]).spaces
    parallel_api_test(env, num_cycles=50)


def _hue_sat(rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Hue (degrees) and saturation of RGB values (..., 3): lighting brightens a disc but keeps its hue."""
    rgb = np.asarray(rgb, float)
    mx, mn = rgb.max(-1), rgb.min(-1)
    c = np.maximum(mx - mn, 1e-9)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    hue = np.where(mx == r, (g - b) / c % 6, np.where(mx == g, (b - r) / c + 2, (r - g) / c + 4)) * 60
    return hue, (mx - mn) / np.maximum(mx, 1e-9)


def _colour_near(img: np.ndarray, scenario, point: np.ndarray, i: int, half: int = 2) -> bool:
    """Robot i's palette hue (within 15 degrees, saturated) in the pixels around world ``point``."""
    from epso.palette import robot_rgb
    from sim.scene.cameras import top_view_pixels

    col, row = top_view_pixels(scenario, np.asarray(point, float)[None], img.shape[1], img.shape[0])[0].astype(int)
    window = img[max(0, row - half): row + half + 1, max(0, col - half): col + half + 1]
    hue, sat = _hue_sat(window)
    want, _ = _hue_sat(np.array(robot_rgb(i), float))
    return bool(((np.abs((hue - want + 180) % 360 - 180) < 15) & (sat > 0.4)).any())


def test_render_rgb_array_shows_each_robot_where_it_is() -> None:
    """render() is a real top view: its shape, each robot's colour at its pose, the learner's moving with it."""
    env = gym.make("epso-sim/Warehouse-v0", render_mode="rgb_array", dynamics="kinematic", action="twist",
                   render_width=480)
    obs, _ = env.reset(seed=0)
    fleet = env.unwrapped.fleet
    img = env.render()
    assert img.dtype == np.uint8 and img.shape[1] == 480 and img.shape[2] == 3 and img.std() > 20
    start = fleet.obs.pose[:, :2].copy()
    for i in range(len(start)):
        assert _colour_near(img, fleet.scenario, start[i], i), f"robot {i} not drawn at its start"
    for _ in range(60):  # 2.4 s towards the goal: the learner moves well over a disc's width
        obs, *_ = env.step(_go_to_goal(obs))
    moved = env.render()
    now = fleet.obs.pose[0, :2]
    assert np.hypot(*(now - start[0])) > 1.5
    assert _colour_near(moved, fleet.scenario, now, 0)
    assert not _colour_near(moved, fleet.scenario, start[0], 0, half=1)  # nothing of it left where it stood
    assert _colour_near(moved, fleet.scenario, fleet.goals[0], 0)  # its goal marker
    env.close()
    assert sim.envs.WarehouseEnv(dynamics="kinematic").render() is None  # no render mode: nothing drawn
    with pytest.raises(ParameterError, match="env.render_mode"):
        sim.envs.WarehouseEnv(render_mode="human")


def test_parallel_env_renders_every_agent() -> None:
    env = sim.envs.parallel_env(family="warehouse", family_params={"robots": 3}, dynamics="kinematic",
                                render_mode="rgb_array", render_width=256)
    env.reset(seed=1)
    img = env.render()
    assert img.shape[1:] == (256, 3)
    for i, p in enumerate(env.fleet.obs.pose[:, :2]):
        assert _colour_near(img, env.fleet.scenario, p, i), env.possible_agents[i]
    env.close()


def test_batched_vector_env_is_a_sync_vector_env_in_workers() -> None:
    """sim.envs.vector_env (3 envs on 2 processes) steps exactly as gymnasium's SyncVectorEnv of the same envs,
    through 1 s episodes so the next-step autoresets and their infos are compared too."""
    from functools import partial

    kw = {"dynamics": "kinematic", "observation": "flat", "time_limit_s": 1.0, "family": "warehouse",
          "family_params": {"robots": 1}}  # no followers: an autoreset does not replan
    ref = gym.vector.SyncVectorEnv([partial(sim.envs.WarehouseEnv, **kw) for _ in range(3)])
    vec = gym.make_vec("epso-sim/Warehouse-v0", num_envs=3, vectorization_mode="vector_entry_point", workers=2, **kw)
    assert isinstance(vec, sim.envs.FleetVectorEnv) and vec.sizes == [2, 1]
    o_ref, i_ref = ref.reset(seed=5)
    o_vec, i_vec = vec.reset(seed=5)
    assert np.array_equal(o_ref, o_vec) and list(i_ref) == list(i_vec)
    rng, ends = np.random.default_rng(0), 0
    for _ in range(60):
        a = rng.uniform(-15, 15, (3, 2)).astype(np.float32)
        want, got = ref.step(a), vec.step(a)
        for x, y in zip(want[:4], got[:4], strict=True):
            assert np.array_equal(x, y)
        assert list(want[4]) == list(got[4]) and all(np.array_equal(want[4][k], got[4][k]) for k in want[4])
        ends += int((want[2] | want[3]).sum())
    assert ends >= 3  # every env ended at least once and was reset by the autoreset
    import os
    import signal

    os.kill(vec._procs[1].pid, signal.SIGKILL)  # a worker dies: the next step says so, and nothing is left running
    vec._procs[1].join()
    with pytest.raises(RuntimeError, match="env worker exited"):
        vec.step(np.zeros((3, 2), np.float32))
    assert vec._procs == []
    with pytest.raises(ParameterError, match="env.observation"):
        sim.envs.vector_env(2, observation="image")


@pytest.mark.parametrize(("workers", "main_share"), [(1, False), (1, True)])
def test_vector_env_dict_observations_through_shared_memory(workers: int, main_share: bool) -> None:
    """Dict observations, float64 actions and the infos' dtypes come back from the shared buffers exactly as
    one SyncVectorEnv gives them, with one worker and with this process stepping a share (main_share)."""
    from functools import partial

    kw = {"dynamics": "kinematic", "time_limit_s": 0.6, "family": "warehouse", "family_params": {"robots": 1}}
    ref = gym.vector.SyncVectorEnv([partial(sim.envs.WarehouseEnv, **kw) for _ in range(3)])
    vec = sim.envs.vector_env(3, workers, main_share=main_share, **kw)
    assert vec.sizes == ([2, 1] if main_share else [3]) and len(vec._procs) == 1
    o_ref, i_ref = ref.reset(seed=11)
    o_vec, i_vec = vec.reset(seed=11)
    assert set(o_vec) == {"ranges", "goal", "velocity"}
    assert all(np.array_equal(o_ref[k], o_vec[k]) and o_vec[k].dtype == np.float32 for k in o_ref)
    assert all(np.array_equal(i_ref[k], i_vec[k]) and i_ref[k].dtype == i_vec[k].dtype for k in i_ref)
    rng, ends = np.random.default_rng(1), 0
    for _ in range(25):
        a = rng.uniform(-15, 15, (3, 2))  # float64: passed on exactly, as SyncVectorEnv passes it
        (ow, *rest_w, iw), (og, *rest_g, ig) = ref.step(a), vec.step(a)
        assert all(np.array_equal(ow[k], og[k]) for k in ow)
        for x, y in zip(rest_w, rest_g, strict=True):
            assert np.array_equal(x, y) and x.dtype == y.dtype
        assert list(iw) == list(ig) and all(np.array_equal(iw[k], ig[k]) and iw[k].dtype == ig[k].dtype for k in iw)
        og["ranges"][:] = -1.0  # the caller's copy: the next step does not see it
        ends += int((rest_w[1] | rest_w[2]).sum())
    assert ends >= 3
    vec.close()
    assert vec._procs == []
