"""One palette: 16 robot colours before a repeat, apart from each other and from the map's
colours, and the same colour for a robot in the MuJoCo scene, the recordings and the figures."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from epso.palette import FLOOR_RGB, ROBOT_RGB, SHELF_RGB, WALL_RGB, hex_color, rgba01, robot_rgb
from epso.scenario import scenario_from_dict


def _dist(a, b) -> float:
    return float(np.linalg.norm(np.subtract(a, b, dtype=float)))


def _lab(rgb) -> np.ndarray:
    """sRGB (0-255) to CIELAB (D65)."""
    c = np.asarray(rgb, dtype=float) / 255.0
    c = np.where(c > 0.04045, ((c + 0.055) / 1.055) ** 2.4, c / 12.92)
    m = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = m @ c / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > 216 / 24389, np.cbrt(xyz), (24389 / 27 * xyz + 16) / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def delta_e2000(rgb1, rgb2, k_l: float = 1.0) -> float:
    """CIEDE2000 colour difference of two sRGB colours; ``k_l`` = 2 weights lightness half, as
    for small marks (a dot, a 1-point line), where a lightness step is hard to see."""
    return delta_e2000_lab(_lab(rgb1), _lab(rgb2), k_l)


def delta_e2000_lab(lab1, lab2, k_l: float = 1.0) -> float:
    """CIEDE2000 (Sharma, Wu and Dalal 2005) of two CIELAB colours."""
    (l1, a1, b1), (l2, a2, b2) = lab1, lab2
    c_bar = (np.hypot(a1, b1) + np.hypot(a2, b2)) / 2
    g = 0.5 * (1 - np.sqrt(c_bar**7 / (c_bar**7 + 25.0**7)))
    a1, a2 = (1 + g) * a1, (1 + g) * a2
    c1, c2 = np.hypot(a1, b1), np.hypot(a2, b2)
    h1, h2 = np.degrees(np.arctan2(b1, a1)) % 360, np.degrees(np.arctan2(b2, a2)) % 360
    dh = 0.0 if c1 * c2 == 0 else (h2 - h1 + 180) % 360 - 180
    d_h = 2 * np.sqrt(c1 * c2) * np.sin(np.radians(dh / 2))
    l_bar, c_bar = (l1 + l2) / 2, (c1 + c2) / 2
    if c1 * c2 == 0:
        h_bar = h1 + h2
    elif abs(h1 - h2) <= 180:
        h_bar = (h1 + h2) / 2
    else:
        h_bar = (h1 + h2 + 360) / 2 if h1 + h2 < 360 else (h1 + h2 - 360) / 2
    t = (1 - 0.17 * np.cos(np.radians(h_bar - 30)) + 0.24 * np.cos(np.radians(2 * h_bar))
         + 0.32 * np.cos(np.radians(3 * h_bar + 6)) - 0.20 * np.cos(np.radians(4 * h_bar - 63)))  # fmt: skip
    s_l = k_l * (1 + 0.015 * (l_bar - 50) ** 2 / np.sqrt(20 + (l_bar - 50) ** 2))
    s_c, s_h = 1 + 0.045 * c_bar, 1 + 0.015 * c_bar * t
    r_t = -np.sin(np.radians(60 * np.exp(-(((h_bar - 275) / 25) ** 2)))) * 2 * np.sqrt(c_bar**7 / (c_bar**7 + 25.0**7))
    dl, dc = (l2 - l1) / s_l, (c2 - c1) / s_c
    return float(np.sqrt(dl**2 + dc**2 + (d_h / s_h) ** 2 + r_t * dc * (d_h / s_h)))


@pytest.mark.parametrize(
    ("lab1", "lab2", "expected"),
    [((50.0, 2.6772, -79.7751), (50.0, 0.0, -82.7485), 2.0425),  # Sharma et al. 2005, table 1, pair 1
     ((50.0, 2.5, 0.0), (73.0, 25.0, -18.0), 27.1492),  # pair 17
     ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644)],  # pair 25
)  # fmt: skip
def test_delta_e2000_matches_the_published_test_data(lab1, lab2, expected):
    assert delta_e2000_lab(lab1, lab2) == pytest.approx(expected, abs=1e-4)
    assert delta_e2000((0, 0, 0), (255, 255, 255)) == pytest.approx(100.0, abs=0.01)  # L* 0 -> 100


def test_robots_look_apart_perceptually():
    """Issue 23 item 16: robot1/robot13 (blue, light blue) and robot8/robot16 (navy, black) read
    as one robot in the viewer, though 114 apart in RGB. Judged by CIEDE2000: every pair >= 15
    (was 12.1, navy vs violet), every pair on a small mark (lightness weighted half) >= 11 (was
    8.1), and the two named pairs >= 35 on a small mark (were 12.1 and 25.1)."""
    colours = [robot_rgb(i) for i in range(16)]
    pairs = list(itertools.combinations(range(16), 2))
    assert min(delta_e2000(colours[i], colours[j]) for i, j in pairs) >= 15.0
    assert min(delta_e2000(colours[i], colours[j], k_l=2.0) for i, j in pairs) >= 11.0
    assert delta_e2000(robot_rgb(0), robot_rgb(12), k_l=2.0) >= 35.0
    assert delta_e2000(robot_rgb(7), robot_rgb(15), k_l=2.0) >= 35.0
    for background in (SHELF_RGB, WALL_RGB, *FLOOR_RGB):
        assert min(delta_e2000(c, background) for c in colours) >= 20.0


def test_sixteen_robots_get_sixteen_distinct_colours():
    colours = [robot_rgb(i) for i in range(16)]
    assert len(set(colours)) == 16
    assert robot_rgb(16) == robot_rgb(0)  # cycles only after 16
    assert min(_dist(a, b) for a, b in itertools.combinations(colours, 2)) >= 70


@pytest.mark.parametrize("background", [SHELF_RGB, WALL_RGB, *FLOOR_RGB])
def test_no_robot_colour_is_near_a_map_colour(background):
    assert min(_dist(c, background) for c in ROBOT_RGB) >= 80


def test_conversions():
    assert rgba01((255, 0, 51), 0.5) == (1.0, 0.0, 0.2, 0.5)
    assert hex_color((31, 102, 217)) == "#1f66d9"


def test_scene_chassis_and_recording_use_the_palette():
    """Robot 2 was red in the scene and orange in the recording: now both take the palette."""
    import mujoco

    from sim.recording.style import robot_color
    from sim.scene import build_scene

    robots = [{"name": f"r{i}", "start": [2.0 + 2.5 * i, 3.0], "goal": [2.0 + 2.5 * i, 17.0]} for i in range(16)]
    scenario = scenario_from_dict({"name": "sixteen", "world": {"width": 44, "height": 20}, "robots": robots})
    scene = build_scene(scenario, with_rays=False)
    for i in range(16):
        gid = mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_GEOM, f"r{i}/chassis")
        np.testing.assert_allclose(scene.model.geom_rgba[gid], rgba01(robot_rgb(i)), atol=1e-6)
        assert tuple(robot_color(i)) == robot_rgb(i)
