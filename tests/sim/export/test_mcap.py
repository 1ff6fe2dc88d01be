"""MCAP export (sim.export): trial --mcap and `export mcap` read back with the mcap reader; rerun loads it."""

from __future__ import annotations

import json
import shutil
import subprocess

import numpy as np
import pytest

pytest.importorskip("mcap_protobuf")
from mcap.reader import make_reader  # noqa: E402
from mcap_protobuf.decoder import DecoderFactory  # noqa: E402

from sim.cli import main  # noqa: E402
from sim.export.mcap_recorder import McapRecorder  # noqa: E402
from sim.trial import run_settings, run_trial, write_result  # noqa: E402

ROBOTS = ("robot1", "robot2", "robot3")
TICKED = ("/tf", "/robots/poses", "/metrics", *(f"/robots/{r}/scan" for r in ROBOTS))
SCHEMAS = {"/scene": "foxglove.SceneUpdate", "/tf": "foxglove.FrameTransforms",
           "/robots/poses": "foxglove.PosesInFrame", "/metrics": "epso-sim metrics", "/events": "foxglove.Log",
           "/result": "epso-sim result",
           **{f"/robots/{r}/scan": "foxglove.LaserScan" for r in ROBOTS}}


def _read(path):
    """Per topic: schema name and the list of (log_time, decoded message)."""
    out: dict[str, tuple[str, list]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.message_encoding == "json":
                value = json.loads(message.data)
            else:
                value = DecoderFactory().decoder_for(channel.message_encoding, schema)(message.data)
            out.setdefault(channel.topic, (schema.name, []))[1].append((message.log_time, value))
    return out


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    """A thesis-env1 trial under MuJoCo (40 sim-s) with the MCAP recorder, and its result dir."""
    d = tmp_path_factory.mktemp("mcap")
    r = run_trial("thesis-env1", "epso-safe", 0, settings=run_settings(time_limit_s=40.0),
                  observer=McapRecorder(d / "live.mcap"))
    write_result(r, d / "out" / "result.json")
    return d, r


def test_channels_schemas_counts_and_timestamps(live) -> None:
    d, r = live
    assert not list(d.glob("*.partial"))
    got = _read(d / "live.mcap")
    assert {t: s for t, (s, _) in got.items()} == SCHEMAS
    ticks = len(r.trajectory)
    for topic in TICKED:
        times = [t for t, _ in got[topic][1]]
        assert len(times) == ticks, topic
        assert times[0] == 0 and times[-1] == round(r.sim_time_s * 1e9), topic
        assert np.all(np.diff(times) > 0), topic  # one message per tick, strictly later each tick
    assert len(got["/scene"][1]) == 1 and len(got["/result"][1]) == 1
    assert got["/result"][1][0][1]["status"] == r.status
    last = got["/robots/poses"][1][-1][1]
    xy = np.array([(p.position.x, p.position.y) for p in last.poses])
    assert np.allclose(xy, [rb.final_position for rb in r.robots], rtol=0, atol=1e-9)
    logs = [m.message for _, m in got["/events"][1]]
    assert logs[-1].startswith(f"status: {r.status}")
    scan = got["/robots/robot1/scan"][1][0][1]
    assert scan.frame_id == "robot1" and len(scan.ranges) == 15 and scan.start_angle < 0 < scan.end_angle


@pytest.mark.slow
def test_events_are_the_results_events_at_their_times(tmp_path) -> None:
    """/events holds one Log per event the result stores (avoidance on/off, stops, contacts, goals) at that
    event's sim time, plus the final status, in time order: a 16-robot crossing that has all of them."""
    r = run_trial("crossing-16", "epso-safe", 0, settings=run_settings(dynamics="kinematic", time_limit_s=50.0),
                  observer=McapRecorder(tmp_path / "c.mcap"))
    logs = _read(tmp_path / "c.mcap")["/events"][1]
    times = [t for t, _ in logs]
    assert times == sorted(times) and logs[-1][1].message.startswith(f"status: {r.status}")
    kinds = {e["kind"] for rb in r.to_dict()["robots"] for e in rb["events"]}
    assert {"avoid_on", "avoid_off", "stop", "contact"} <= kinds
    for rb in r.to_dict()["robots"]:
        mine = [t for t, m in logs if m.message.startswith(f"{rb['name']}: ")]
        assert mine == [round(e["t"] * 1e9) for e in rb["events"]], rb["name"]
    assert len(logs) == 1 + sum(len(rb["events"]) for rb in r.to_dict()["robots"]) > 40


def test_export_from_the_result_dir_is_the_same_trial(live, tmp_path) -> None:
    d, r = live
    assert main(["export", "mcap", str(d / "out"), "-o", str(tmp_path / "again.mcap")]) == 0
    a, b = _read(d / "live.mcap"), _read(tmp_path / "again.mcap")
    assert {t: len(m) for t, (_, m) in a.items()} == {t: len(m) for t, (_, m) in b.items()}
    pa, pb = a["/robots/poses"][1][-1][1].poses, b["/robots/poses"][1][-1][1].poses
    assert [p.position.x for p in pa] == pytest.approx([p.position.x for p in pb], abs=1e-4)


def test_a_trial_that_raises_still_leaves_a_complete_file(tmp_path) -> None:
    def hook(t: float, wheels: np.ndarray) -> None:
        if t > 1.0:
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError):
        run_trial("thesis-env1", "mpso", 0, settings=run_settings(dynamics="kinematic"),
                  observer=McapRecorder(tmp_path / "x.mcap"), control_hook=hook)
    got = _read(tmp_path / "x.mcap")
    assert got["/result"][1][0][1] == {"status": "error", "message": "RuntimeError: boom"}
    assert not (tmp_path / "x.mcap.partial").exists()


def test_cli_errors_are_one_line(tmp_path, capsys) -> None:
    assert main(["export", "mcap", str(tmp_path / "none"), "-o", str(tmp_path / "a.mcap")]) == 2
    assert main(["trial", "thesis-env1", "--planner", "mpso", "--mcap", str(tmp_path / "a.rrd")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {tmp_path / 'none'}: no result.json (write one with `epso-sim trial ... --out "
                   f"{tmp_path / 'none'}`)", f"error: --mcap: {tmp_path / 'a.rrd'}: must end in .mcap"]
    assert not list(tmp_path.iterdir())


WALK = {"name": "walk", "world": {"width": 20, "height": 12}, "obstacles": [],
        "robots": [{"name": "r1", "start": [2, 6], "goal": [18, 6]}],
        "actors": [{"name": "alice", "kind": "person", "path": [[10, 1.5], [10, 3.5]]},
                   {"name": "fork", "kind": "forklift", "path": [[4, 9.5], [16, 9.5]]}]}


def test_realism_trial_has_the_actors_and_the_estimate_in_both_files(tmp_path) -> None:
    """A realism trial with a person and a forklift, recorded as .rrd and MCAP together: /actors (one entity per
    actor, a cylinder and a box, where the result says it was) and /robots/estimates (the EKF's pose) every tick,
    and the .rrd still gets its actors (the pair of observers passes the realism extras on to both)."""
    from epso.scenario import scenario_from_dict
    from sim.recording import TrialRecorder
    from sim.trial.observer import Observers

    obs = Observers(TrialRecorder(tmp_path / "w.rrd"), McapRecorder(tmp_path / "w.mcap"))
    r = run_trial(scenario_from_dict(WALK), "straight", 0, observer=obs, plan=[np.array([[2, 6], [18, 6]], float)],
                  settings=run_settings(realism="nominal", localisation="ekf", time_limit_s=6))
    got = _read(tmp_path / "w.mcap")
    assert got["/actors"][0] == "foxglove.SceneUpdate" and got["/robots/estimates"][0] == "foxglove.PosesInFrame"
    ticks = len(got["/tf"][1])
    assert len(got["/actors"][1]) == len(got["/robots/estimates"][1]) == ticks > 100
    first, last = got["/actors"][1][0][1], got["/actors"][1][-1][1]
    assert [(e.id, len(e.cylinders), len(e.cubes)) for e in last.entities] == [("actor/alice", 1, 0),
                                                                             ("actor/fork", 0, 1)]
    fork = np.array(r.to_dict()["actors"][1]["trajectory"])
    x0, x1 = first.entities[1].cubes[0].pose.position.x, last.entities[1].cubes[0].pose.position.x
    assert x1 - x0 > 3 and x1 == pytest.approx(fork[-1, 0], abs=0.05)
    est = got["/robots/estimates"][1][-1][1].poses[0].position
    gap = np.hypot(est.x - r.robots[0].final_position[0], est.y - r.robots[0].final_position[1])
    assert 0 < gap < 1.0  # the estimate, near the truth but not it
    if shutil.which("rerun"):
        out = subprocess.run(["rerun", "rrd", "print", str(tmp_path / "w.rrd")], capture_output=True, text=True)
        assert "/world/actors/fork" in out.stdout + out.stderr


def test_export_of_a_realism_trial_drives_it_with_its_realism(tmp_path, capsys) -> None:
    """`export mcap` of a trial run with --realism and --localisation re-drives it with the stored realism (the
    same noise draws from the seed): it matches, and the actors and the estimate are in the file as live."""
    import yaml

    floor = tmp_path / "walk.yaml"
    floor.write_text(yaml.safe_dump(WALK))
    out, live = tmp_path / "out", tmp_path / "live.mcap"
    assert main(["trial", str(floor), "--planner", "mpso", "--dynamics", "kinematic", "--realism", "nominal",
                 "--localisation", "ekf", "--time-limit", "6", "--out", str(out), "--mcap", str(live),
                 "--exit-zero"]) == 0
    capsys.readouterr()
    assert main(["export", "mcap", str(out), "-o", str(tmp_path / "again.mcap"), "--scenario", str(floor)]) == 0
    assert "matches" in capsys.readouterr().out
    a, b = _read(live), _read(tmp_path / "again.mcap")
    assert {t: len(m) for t, (_, m) in a.items()} == {t: len(m) for t, (_, m) in b.items()}
    assert len(b["/actors"][1]) == len(b["/robots/estimates"][1]) == len(b["/tf"][1])
    ea, eb = a["/robots/estimates"][1][-1][1].poses[0].position, b["/robots/estimates"][1][-1][1].poses[0].position
    assert (ea.x, ea.y) == pytest.approx((eb.x, eb.y), abs=1e-6)


@pytest.mark.skipif(shutil.which("rerun") is None, reason="no rerun CLI")
def test_rerun_converts_it_to_a_valid_rrd(live, tmp_path) -> None:
    d, _ = live
    out = tmp_path / "from-mcap.rrd"
    subprocess.run(["rerun", "mcap", "convert", str(d / "live.mcap"), "-o", str(out)], check=True,
                   capture_output=True)
    proc = subprocess.run(["rerun", "rrd", "verify", str(out)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.slow
def test_16_robot_mcap_is_at_most_twice_its_rrd(tmp_path) -> None:
    from sim.recording import TrialRecorder
    from sim.trial.observer import Observers

    obs = Observers(TrialRecorder(tmp_path / "c.rrd"), McapRecorder(tmp_path / "c.mcap"))
    run_trial("crossing-16", "epso-safe", 0, settings=run_settings(dynamics="kinematic", time_limit_s=30.0),
              observer=obs)
    mcap, rrd = (tmp_path / "c.mcap").stat().st_size, (tmp_path / "c.rrd").stat().st_size
    assert mcap <= 2 * rrd, (mcap, rrd)
