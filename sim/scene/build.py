"""The MuJoCo scene of a scenario, built in code with MjSpec, and the name map trials need.

``build_scene(scenario)`` makes a floor sized to the world, the walls, one geom per obstacle
(box -> box, circle -> cylinder, class ``shelf``), two cameras (``top``: orthographic, framing
the whole world; ``perspective``) and one robot (models/diffdrive.xml via ``sim.scene.robot``)
per scenario robot, attached with the prefix ``<name>/`` at its start, facing its heading.

``Scene.index`` (a ``SceneIndex``) holds numpy int arrays in scenario robot order, so a trial
loop reads every robot at once by fancy indexing::

    scene = build_scene(load_scenario("thesis-env1"))
    m, d, ix = scene.model, scene.make_data(), scene.index
    d.ctrl[ix.actuator] = ix.geometry.wheel_speeds(v, omega)   # (R, 2) left, right
    mujoco.mj_step(m, d)
    poses = ix.poses(d)                # (R, 3) x, y, yaw
    rays = ix.ray_distances(d)         # (R, K); -1 = nothing within range
    who = ix.geom_robot[d.contact.geom[:d.ncon]]   # robot of each contact geom, -1 if none
    kind = ix.geom_kind[d.contact.geom[:d.ncon]]   # GEOM_FLOOR / WALL / SHELF / ROBOT

The model compiles as written to MJCF (``Scene.to_xml``) that stock MuJoCo loads.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import mujoco
import numpy as np

from epso.errors import InputError
from epso.palette import FLOOR_RGB, SHELF_RGB, WALL_RGB, rgba01, robot_rgb
from epso.scenario.model import Box, Circle, Scenario, load_scenario
from sim.actors.scene import add_actors
from sim.scene.cameras import OFFSCREEN_SIZE, add_cameras, top_camera_fovy
from sim.scene.robot import (
    RobotGeometry,
    planar_poses,
    planar_twists,
    ray_distances,
    ray_frames,
    ray_layout,
    ray_name,
    robot_geometry,
    robot_spec,
    yaw_quat,
)
from sim.scene.sensors import fit_sensors, sensor_rows

DEFAULT_TIMESTEP = 0.004
"""MuJoCo step of every trial unless set: the largest that keeps a 0.5 ms reference's statuses, contact
counts, times and lengths (within 1 %) in scripts/studies/timestep_study.py (docs/trials.md "Timestep")."""
MAX_TIMESTEP = 0.005
"""Largest step the robot is tested stable at (implicitfast, elliptic cones)."""
MIN_TIMESTEP = 0.0001
"""Smallest step accepted: 40 x the default's cost already; 1e-9 asked for 45 GiB of buffers."""
FLOOR_TILE_M = 5.0

SHELF_RGBA = rgba01(SHELF_RGB)
WALL_RGBA = rgba01(WALL_RGB)

GEOM_OTHER, GEOM_FLOOR, GEOM_WALL, GEOM_SHELF, GEOM_ROBOT = range(5)

COLLIDE_FLOOR, COLLIDE_STATIC = 1, 2
"""Collision bits (contype, conaffinity 0) of the floor and of shelves/walls; models/diffdrive.xml
gives wheels and casters conaffinity 1 (floor only) and the chassis contype 4, conaffinity 7
(floor, shelves, walls, chassis), so wheel-robot, wheel-shelf and caster-robot pairs never exist."""


@dataclass(frozen=True, eq=False)
class SceneIndex:
    """Where each robot and obstacle lives in the compiled model. Arrays are in scenario robot order.

    Per robot r (R robots, K rays each; ``[:, 0]`` is left, ``[:, 1]`` right):
    ``body[r]`` root body id; ``qpos_adr[r]``/``qvel_adr[r]`` free-joint addresses (7 / 6 wide);
    ``wheel_joint``, ``wheel_qpos_adr``, ``wheel_dof_adr``, ``actuator`` (R, 2);
    ``robot_geoms[r]`` geom ids of robot r; ``ray_rows`` (R, K) sensordata rows and ``ray_site``
    (R, K) site ids of its rays; ``ray_sector``/``ray_angle`` (K,) sector and robot-frame angle.
    Static: ``shelf_geoms`` (in scenario.obstacles order), ``wall_geoms``, ``floor_geom``.
    Per geom: ``geom_robot`` (ngeom,) owning robot or -1; ``geom_kind`` (ngeom,) GEOM_* code.
    """

    robot_names: tuple[str, ...]
    body: np.ndarray
    qpos_adr: np.ndarray
    qvel_adr: np.ndarray
    wheel_joint: np.ndarray
    wheel_qpos_adr: np.ndarray
    wheel_dof_adr: np.ndarray
    actuator: np.ndarray
    robot_geoms: tuple[np.ndarray, ...]
    ray_rows: np.ndarray
    ray_site: np.ndarray
    ray_sector: np.ndarray
    ray_angle: np.ndarray
    shelf_geoms: np.ndarray
    wall_geoms: np.ndarray
    floor_geom: int
    geom_robot: np.ndarray
    geom_kind: np.ndarray
    geometry: RobotGeometry
    gyro_rows: np.ndarray | None = None
    """(R,) sensordata rows of each chassis gyro's z (yaw rate), when the scene has gyros (sim.realism)."""
    lidar_rows: np.ndarray | None = None
    """(R, L) sensordata rows of each chassis' localisation scanner, when the scene has one (sim.realism)."""

    @property
    def n_robots(self) -> int:
        return len(self.robot_names)

    @property
    def ray_range(self) -> float:
        return self.geometry.ray_range

    def poses(self, data: mujoco.MjData) -> np.ndarray:
        """(R, 3) x, y, yaw of every robot."""
        return planar_poses(data.qpos, self.qpos_adr)

    def twists(self, data: mujoco.MjData) -> np.ndarray:
        """(R, 2) forward speed and yaw rate of every robot."""
        return planar_twists(data.qpos, data.qvel, self.qpos_adr, self.qvel_adr)

    def wheel_rates(self, data: mujoco.MjData) -> np.ndarray:
        """(R, 2) measured wheel rates (rad/s), left and right."""
        return data.qvel[self.wheel_dof_adr]

    def set_wheel_speeds(self, data: mujoco.MjData, wheels: np.ndarray) -> None:
        """Command wheel rates (R, 2) in rad/s, clipped to the actuators' ctrlrange."""
        limit = self.geometry.max_wheel_speed
        data.ctrl[self.actuator] = np.clip(wheels, -limit, limit)

    def ray_distances(self, data: mujoco.MjData) -> np.ndarray:
        """(R, K) rangefinder readings in metres from the chassis rim; -1 = nothing within range."""
        return ray_distances(data.sensordata, self.ray_rows, self.ray_range)

    def ray_frames(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Ray origins and unit directions, (R, K, 3) each, after mj_forward/mj_step."""
        return ray_frames(data.site_xpos, data.site_xmat, self.ray_site)


@dataclass(frozen=True, eq=False)
class Scene:
    """A compiled scene: the spec it came from, the model, and the name map."""

    scenario: Scenario
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    index: SceneIndex

    def make_data(self) -> mujoco.MjData:
        """Fresh MjData with every robot at its start pose, kinematics and sensors computed."""
        data = mujoco.MjData(self.model)
        mujoco.mj_forward(self.model, data)
        return data

    def to_xml(self) -> str:
        """MJCF of the whole scene that stock MuJoCo loads without project code."""
        return self.spec.to_xml()


def build_scene(
    scenario: Scenario | str,
    *,
    with_rays: bool = True,
    timestep: float = DEFAULT_TIMESTEP,
    gyro: bool = False,
    lidar_rays: int = 0,
) -> Scene:
    """Build and compile the scene of ``scenario`` (a Scenario, path or built-in name).

    ``gyro=True`` fits each chassis with a MuJoCo gyro (sim.realism's IMU), ``lidar_rays`` > 0 with
    a localisation scanner of that many rays; the scenario's actors become mocap bodies
    (sim.actors.scene). ``with_rays=False`` leaves the rangefinders out (``index.ray_rows`` is then (R, 0));
    ``timestep`` must lie in [MIN_TIMESTEP, MAX_TIMESTEP] (InputError otherwise). A robot block outside
    the model's tested envelope raises ScenarioError (see ``sim.scene.robot.check_buildable``).
    """
    scenario = load_scenario(scenario)
    if not MIN_TIMESTEP <= timestep <= MAX_TIMESTEP:
        raise InputError(f"timestep: must be in [{MIN_TIMESTEP:g}, {MAX_TIMESTEP:g}] s (got {timestep})")
    spec = _base_spec(scenario, timestep)
    _add_floor(spec, scenario)
    wall_names = _add_obstacles(spec, scenario.walls, "wall", WALL_RGBA)
    shelf_names = _add_obstacles(spec, scenario.obstacles, "shelf", SHELF_RGBA)
    add_cameras(spec, scenario)
    for i, r in enumerate(scenario.robots):
        child = robot_spec(scenario.robot, with_rays=with_rays, rgba=rgba01(robot_rgb(i)))
        child.option.timestep = timestep  # the scene's options rule; equal values do not conflict
        fit_sensors(child, robot_geometry(scenario.robot), gyro, lidar_rays)
        frame = spec.worldbody.add_frame(pos=[r.start[0], r.start[1], 0.0], quat=yaw_quat(r.heading))
        spec.attach(child, frame=frame, prefix=f"{r.name}/")
    add_actors(spec, scenario.actors)
    model = spec.compile()
    model.cam_fovy[_id(model, mujoco.mjtObj.mjOBJ_CAMERA, "top")] = top_camera_fovy(
        scenario, OFFSCREEN_SIZE[0] / OFFSCREEN_SIZE[1]
    )  # the full extent, also where the compiler's limit clipped it
    index = _index(scenario, model, shelf_names, wall_names, with_rays)
    if gyro or lidar_rays:
        index = replace(index, **sensor_rows(model, index.robot_names, gyro, lidar_rays))
    return Scene(scenario=scenario, spec=spec, model=model, index=index)


def _base_spec(scenario: Scenario, timestep: float) -> mujoco.MjSpec:
    """Empty spec with the physics options, visual settings and statistics of the scene."""
    spec = mujoco.MjSpec()
    spec.modelname = scenario.name
    spec.compiler.degree = False
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    vis = spec.visual
    vis.global_.offwidth, vis.global_.offheight = OFFSCREEN_SIZE
    vis.quality.shadowsize = 0
    vis.map.zfar = 50.0
    vis.headlight.ambient = [0.35, 0.35, 0.35]
    vis.headlight.diffuse = [0.55, 0.55, 0.55]
    vis.headlight.specular = [0.05, 0.05, 0.05]
    w, h = scenario.world.width, scenario.world.height
    spec.stat.center = [0.5 * w, 0.5 * h, 0.0]
    spec.stat.extent = max(w, h)
    return spec


def _add_floor(spec: mujoco.MjSpec, scenario: Scenario) -> None:
    """A plane exactly covering the world, with a faint checker of FLOOR_TILE_M squares."""
    w, h = scenario.world.width, scenario.world.height
    spec.add_texture(
        name="sky",
        type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
        rgb1=[0.62, 0.72, 0.86],
        rgb2=[0.95, 0.96, 0.98],
        width=64,
        height=384,
    )
    spec.add_texture(
        name="floor",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=list(rgba01(FLOOR_RGB[0])[:3]),
        rgb2=list(rgba01(FLOOR_RGB[1])[:3]),
        width=64,
        height=64,
    )
    mat = spec.add_material(name="floor", texuniform=True, texrepeat=[0.5 / FLOOR_TILE_M] * 2)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    spec.worldbody.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.5 * w, 0.5 * h, FLOOR_TILE_M],
        pos=[0.5 * w, 0.5 * h, 0.0],
        material="floor",
        contype=COLLIDE_FLOOR,
        conaffinity=0,
    )
    spec.worldbody.add_light(name="sun", pos=[0.5 * w, 0.5 * h, 50.0], dir=[0.3, 0.2, -1.0],
                             type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                             diffuse=[0.45, 0.45, 0.45], castshadow=False)


def _add_obstacles(
    spec: mujoco.MjSpec, obstacles: tuple, classname: str, rgba: tuple[float, ...]
) -> list[str]:
    """One static geom per obstacle in a default class ``classname``; returns the geom names in order.

    Each obstacle sits in its own static body (no joint): MuJoCo's broadphase works on body
    bounding boxes, so a robot only meets the obstacles near it, where with all of them in the
    world body every robot overlaps the world's box and every tick walks its geom tree.
    """
    default = spec.add_default(classname, spec.default)
    default.geom.rgba = list(rgba)
    default.geom.friction = [0.6, 0.005, 0.0001]
    default.geom.contype, default.geom.conaffinity = COLLIDE_STATIC, 0
    names: list[str] = []
    for i, o in enumerate(obstacles):
        name = o.name.replace("/", "_")  # "/" is the robots' prefix separator
        if name in names or spec.geom(name):
            name = f"{name}-{i}"  # scenario obstacle names need not be unique
        if isinstance(o, Box):
            hx, hy = 0.5 * (o.max[0] - o.min[0]), 0.5 * (o.max[1] - o.min[1])
            body = spec.worldbody.add_body(pos=[o.min[0] + hx, o.min[1] + hy, 0.5 * o.height])
            body.add_geom(name=name, default=default, type=mujoco.mjtGeom.mjGEOM_BOX, size=[hx, hy, 0.5 * o.height])
        elif isinstance(o, Circle):
            body = spec.worldbody.add_body(pos=[o.center[0], o.center[1], 0.5 * o.height])
            body.add_geom(name=name, default=default, type=mujoco.mjtGeom.mjGEOM_CYLINDER,
                          size=[o.radius, 0.5 * o.height, 0.0])
        else:  # pragma: no cover - the scenario schema admits only boxes and circles
            raise TypeError(f"unknown obstacle {o!r}")
        names.append(name)
    return names


def _id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(model, obj, name)
    if i < 0:
        raise KeyError(f"{name} not in the compiled scene")
    return i


def _index(
    scenario: Scenario,
    model: mujoco.MjModel,
    shelf_names: list[str],
    wall_names: list[str],
    with_rays: bool,
) -> SceneIndex:
    """Resolve names to ids once, into arrays."""
    J, B, G, A, S, SE = (mujoco.mjtObj.mjOBJ_JOINT, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM,
                         mujoco.mjtObj.mjOBJ_ACTUATOR, mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_SENSOR)
    names = tuple(r.name for r in scenario.robots)
    layout = ray_layout(scenario.robot)
    n_rays = layout.n_rays if with_rays else 0
    body = np.array([_id(model, B, f"{n}/base") for n in names])
    root = np.array([_id(model, J, f"{n}/root") for n in names])
    wheels = np.array([[_id(model, J, f"{n}/{s}_wheel") for s in ("left", "right")] for n in names])
    actuator = np.array([[_id(model, A, f"{n}/{s}_wheel") for s in ("left", "right")] for n in names])
    sensors = np.array([[_id(model, SE, f"{n}/{ray_name(k)}") for k in range(n_rays)] for n in names],
                       dtype=int).reshape(len(names), n_rays)
    sites = np.array([[_id(model, S, f"{n}/{ray_name(k)}") for k in range(n_rays)] for n in names],
                     dtype=int).reshape(len(names), n_rays)

    geom_robot = np.full(model.ngeom, -1, dtype=int)
    root_of_geom = model.body_rootid[model.geom_bodyid]
    for r, b in enumerate(body):
        geom_robot[root_of_geom == b] = r
    shelves = np.array([_id(model, G, n) for n in shelf_names], dtype=int)
    walls = np.array([_id(model, G, n) for n in wall_names], dtype=int)
    floor = _id(model, G, "floor")
    kind = np.full(model.ngeom, GEOM_OTHER, dtype=np.int8)
    kind[geom_robot >= 0] = GEOM_ROBOT
    kind[shelves] = GEOM_SHELF
    kind[walls] = GEOM_WALL
    kind[floor] = GEOM_FLOOR
    return SceneIndex(
        robot_names=names,
        body=body,
        qpos_adr=model.jnt_qposadr[root].copy(),
        qvel_adr=model.jnt_dofadr[root].copy(),
        wheel_joint=wheels,
        wheel_qpos_adr=model.jnt_qposadr[wheels],
        wheel_dof_adr=model.jnt_dofadr[wheels],
        actuator=actuator,
        robot_geoms=tuple(np.flatnonzero(geom_robot == r) for r in range(len(names))),
        ray_rows=model.sensor_adr[sensors] if n_rays else sensors,
        ray_site=sites,
        ray_sector=layout.sectors[:n_rays].copy(),
        ray_angle=layout.angles[:n_rays].copy(),
        shelf_geoms=shelves,
        wall_geoms=walls,
        floor_geom=floor,
        geom_robot=geom_robot,
        geom_kind=kind,
        geometry=robot_geometry(scenario.robot),
    )

