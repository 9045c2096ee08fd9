"""Cabinet scenarios: what objects stand where, with which true theta, and where the targets are.

A scenario is plain data (no PyBullet), so that it can be generated from a seed, written to YAML
or JSON, edited by hand and loaded back. The generator draws everything from one
``numpy.random.Generator`` seeded by the scenario seed and rounds every number it stores, so the
same seed gives the same scenario byte for byte (``to_yaml`` / ``to_json`` identical).

Object model (true theta by construction): a movable object answers a planar push with
F = k (p - p_rest) + c v + f sign(v). The world applies -k (p - p_rest) - c v as an external force
every physics step and sets the friction so that mu m g = f. A fixed object is a static body.
"""
from __future__ import annotations

import json
import math
import pathlib
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import yaml

SHAPES = ('box', 'cylinder', 'bottle', 'irregular')
THETA_MAX = (400.0, 400.0, 20.0)
GRAVITY_M_S2 = 9.81
PHYSICS_DT_S = 1.0 / 240.0
DECIMALS = 5
WORKSPACE_MIN_XY = (0.30, 0.05)
WORKSPACE_MAX_XY = (0.85, 0.60)
HOME_EE_XY = (0.575, 0.08)
# Shadow of the arm at home below the tallest object (0.245 m): where a 0.245 m column on the
# shelf touches the arm (closest points; casting down misses links the ray starts inside),
# dilated by 1 cm, convex hull. Generated objects stay out of it so the arm never starts in one.
HOME_KEEPOUT = ((0.489, 0.061), (0.495, 0.035), (0.515, 0.009), (0.541, -0.001), (0.623, -0.001),
                (0.67, 0.014), (0.685, 0.04), (0.69, 0.061), (0.69, 0.133), (0.68, 0.179),
                (0.67, 0.205), (0.659, 0.22), (0.634, 0.246), (0.608, 0.256), (0.551, 0.256),
                (0.531, 0.241), (0.495, 0.123), (0.489, 0.102))
# Targets stay where the arm can put its control point without its body touching the cabinet.
# paip_control.reachability measures where that is (the controller's rest posture, 2 cm of
# clearance, the planners' arm_clearance_m): x from 0.40-0.44 to 0.71-0.73 m and y up to
# 0.51 m; the elbow, 0.5 m up and 12 cm thick, reaches the side walls with the end effector
# 10 cm from them. A 9 cm side margin put targets where the planners now refuse to go.
TARGET_MARGIN_SIDES_M = 0.15
TARGET_MARGIN_FRONT_M = 0.15
TARGET_MARGIN_BACK_M = 0.10
WALL_CLEARANCE_M = 0.01
OBJECT_GAP_M = 0.004
CIRCLE_SEGMENTS = 16
MIN_HEIGHT_M = 0.15
MAX_HEIGHT_M = 0.24
INOPERABLE_PROBABILITY = 0.3
# Where an operable object's true theta = [k N/m, c N s/m, f N] is drawn: what this arm can push.
# paip_control clamps the planar push at 10 N and perception proves an object inoperable when
# it resists more than 8 N at rest (paip_bringup.yaml), so an "operable" object must start
# moving below 8 N (f <= 5 N plus c v at the 0.05 m/s approach, c <= 60: 3 N) and keep moving
# under 10 N while pushed a few cm aside (k <= 80 N/m: 4 N at 5 cm). The first generator drew
# up to theta_max (k 350, c 300, f 15): such objects are operable by theta_max but no push of
# this arm moves them, so perception rightly called them inoperable and E3 (all movable, as in
# the paper) lost half its episodes to "unreachable" targets inside them.
OPERABLE_THETA_RANGE = ((10.0, 80.0), (5.0, 60.0), (0.5, 5.0))
# The estimator's benchmark range: operable objects across most of theta_max (its pushes may
# reach 60 N; it measures perception, not what the loop's 10 N arm can move).
ESTIMATOR_THETA_RANGE = ((10.0, 350.0), (5.0, 300.0), (1.0, 15.0))
TARGET_IN_OBJECT_PROBABILITY = 0.5
# How targets are drawn. 'mixed' (the default): with TARGET_IN_OBJECT_PROBABILITY at the centre
# of an operable object standing in the target window, else anywhere in the window (about half
# of E4's targets then lie free, where the baselines need no push). 'occupied': a uniform point
# of the window inside an operable object, the case Fig. 6 of the paper shows as representative
# of E4 (the target occupied by a movable object, which only pushing reaches); where no operable
# object reaches the window (10 of E4's 36 objects_1..6 cabinets), the target lies anywhere in it.
# 'covered': as 'occupied', and where no operable object reaches the window one is moved there to
# hold the target (the rest of the layout stays), so that every target needs a push: the reading
# of the paper's baseline test in which its model-based planner, which never pushes, succeeds
# about one time in ten. The layout then differs from the seed's other placements.
DEFAULT_TARGET_PLACEMENT = 'mixed'
TARGET_PLACEMENTS = (DEFAULT_TARGET_PLACEMENT, 'occupied', 'covered')
SCHEMA_VERSION = 1
MAX_FRICTION_COEFFICIENT = 8.0


class ScenarioError(ValueError):
    """A scenario (file or request) is malformed or cannot be generated."""


@dataclass
class ObjectSpec:
    """One object on the shelf. Positions in world (m); the object stands on the shelf (z = 0).

    dims: box [size_x, size_y, height]; cylinder and bottle [radius, height];
    irregular [height] with ``vertices`` the footprint polygon (object frame, counter-clockwise,
    convex) that is extruded to a prism.
    """

    id: int
    shape: str
    xy: list[float]
    yaw: float
    dims: list[float]
    mass_kg: float
    theta: list[float]
    fixed: bool = False
    vertices: list[list[float]] = field(default_factory=list)
    contact_stiffness: float = 3.0e4
    contact_damping: float = 300.0

    @property
    def height_m(self) -> float:
        """Height of the object above the shelf."""
        return float(self.dims[-1])

    def operable(self) -> bool:
        """True when the arm may push it: movable and every theta component below theta_max."""
        return (not self.fixed) and all(t < m for t, m in zip(self.theta, THETA_MAX))

    def operational_cost(self) -> float:
        """D = mean(theta / theta_max), 1 when inoperable (paper eq. 5)."""
        if not self.operable():
            return 1.0
        return float(np.mean(np.asarray(self.theta) / np.asarray(THETA_MAX)))

    def local_footprint(self) -> np.ndarray:
        """Footprint polygon in the object frame, (N, 2), counter-clockwise."""
        if self.shape == 'box':
            hx, hy = self.dims[0] / 2.0, self.dims[1] / 2.0
            return np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
        if self.shape in ('cylinder', 'bottle'):
            angles = np.linspace(0.0, 2.0 * math.pi, CIRCLE_SEGMENTS, endpoint=False)
            return self.dims[0] * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        if self.shape == 'irregular':
            return np.asarray(self.vertices, dtype=float)
        raise ScenarioError(f'object {self.id}: unknown shape {self.shape!r}')

    def footprint(self, xy: np.ndarray | None = None, yaw: float | None = None) -> np.ndarray:
        """Footprint polygon in world at the given (default: rest) planar pose, (N, 2)."""
        xy = np.asarray(self.xy if xy is None else xy, dtype=float)
        yaw = self.yaw if yaw is None else yaw
        c, s = math.cos(yaw), math.sin(yaw)
        rot = np.array([[c, -s], [s, c]])
        return self.local_footprint() @ rot.T + xy


@dataclass
class Scenario:
    """A whole cabinet: objects, task targets (world, m) and how it was made."""

    seed: int = 0
    name: str = ''
    workspace_min_xy: list[float] = field(default_factory=lambda: list(WORKSPACE_MIN_XY))
    workspace_max_xy: list[float] = field(default_factory=lambda: list(WORKSPACE_MAX_XY))
    objects: list[ObjectSpec] = field(default_factory=list)
    targets: list[list[float]] = field(default_factory=list)
    fixed_probability: float = 0.0
    inoperable_probability: float = 0.0
    target_placement: str = DEFAULT_TARGET_PLACEMENT
    fill_ratio: float = 0.0
    shapes: list[str] = field(default_factory=lambda: list(SHAPES))
    schema_version: int = SCHEMA_VERSION

    def to_dict(self) -> dict[str, Any]:
        """Plain, ordered dictionary (what the YAML and JSON files hold)."""
        return asdict(self)

    def to_yaml(self) -> str:
        """YAML text; identical for identical scenarios."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=None,
                              width=99)

    def to_json(self) -> str:
        """JSON text; identical for identical scenarios."""
        return json.dumps(self.to_dict(), indent=1)

    def save(self, path: str | pathlib.Path) -> None:
        """Write to .yaml/.yml or .json (chosen by the suffix)."""
        path = pathlib.Path(path)
        text = self.to_json() if path.suffix == '.json' else self.to_yaml()
        path.write_text(text)

    def achieved_fill_ratio(self) -> float:
        """Fraction of the workspace area the object footprints cover."""
        area = sum(polygon_area(o.footprint()) for o in self.objects)
        size = np.asarray(self.workspace_max_xy) - np.asarray(self.workspace_min_xy)
        return float(area / (size[0] * size[1]))

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Scenario:
        """Build and validate a scenario from a dictionary (hand-written files included)."""
        if not isinstance(data, dict):
            raise ScenarioError('a scenario must be a mapping')
        known = set(cls.__dataclass_fields__)
        unknown = set(data) - known
        if unknown:
            raise ScenarioError(f'unknown scenario keys: {sorted(unknown)}')
        objects = [_object_from_dict(i, o) for i, o in enumerate(data.get('objects', []))]
        fields = {k: v for k, v in data.items() if k != 'objects'}
        scenario = cls(**fields, objects=objects)
        validate(scenario)
        return scenario


def _object_from_dict(index: int, data: dict[str, Any]) -> ObjectSpec:
    """One object from a file; ``id`` defaults to its index, theta of fixed to theta_max."""
    data = dict(data)
    data.setdefault('id', index)
    data.setdefault('yaw', 0.0)
    if data.get('fixed') and 'theta' not in data:
        data['theta'] = list(THETA_MAX)
    if 'mass_kg' not in data:
        data['mass_kg'] = 1.0
    known = set(ObjectSpec.__dataclass_fields__)
    unknown = set(data) - known
    if unknown:
        raise ScenarioError(f'object {index}: unknown keys {sorted(unknown)}')
    try:
        obj = ObjectSpec(**data)
    except TypeError as error:
        raise ScenarioError(f'object {index}: {error}') from None
    obj.xy = [float(v) for v in obj.xy]
    obj.dims = [float(v) for v in obj.dims]
    obj.theta = [float(v) for v in obj.theta]
    return obj


def validate(scenario: Scenario) -> None:
    """Refuse what the world cannot build: bad shapes, sizes, masses, theta, targets."""
    ids = [o.id for o in scenario.objects]
    if len(set(ids)) != len(ids):
        raise ScenarioError(f'object ids must be unique, got {ids}')
    expected_dims = {'box': 3, 'cylinder': 2, 'bottle': 2, 'irregular': 1}
    for o in scenario.objects:
        if o.shape not in SHAPES:
            raise ScenarioError(f'object {o.id}: shape {o.shape!r} is not one of {SHAPES}')
        if len(o.xy) != 2 or len(o.theta) != 3 or len(o.dims) != expected_dims[o.shape]:
            raise ScenarioError(
                f'object {o.id}: needs xy[2], theta[3] and dims[{expected_dims[o.shape]}]')
        values = [*o.xy, o.yaw, *o.dims, o.mass_kg, *o.theta]
        if not all(math.isfinite(v) for v in values):
            raise ScenarioError(f'object {o.id}: non-finite value')
        if min(o.dims) <= 0.0 or o.mass_kg <= 0.0 or min(o.theta) < 0.0:
            raise ScenarioError(f'object {o.id}: dims and mass must be > 0, theta >= 0')
        if o.shape == 'irregular' and len(o.vertices) < 3:
            raise ScenarioError(f'object {o.id}: an irregular object needs >= 3 vertices')
    for t in scenario.targets:
        if len(t) != 3 or not all(math.isfinite(v) for v in t):
            raise ScenarioError(f'target {t}: needs 3 finite coordinates')
    if not 1 <= len(scenario.targets) <= 3:
        raise ScenarioError(f'a scenario needs 1 to 3 targets, got {len(scenario.targets)}')


def load(path: str | pathlib.Path) -> Scenario:
    """Read a scenario from a YAML (.yaml/.yml) or JSON (.json) file."""
    path = pathlib.Path(path)
    try:
        text = path.read_text()
    except OSError as error:
        raise ScenarioError(f'cannot read scenario file {path}: {error}') from None
    try:
        data = json.loads(text) if path.suffix == '.json' else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as error:
        raise ScenarioError(f'{path}: not valid {path.suffix[1:]}: {error}') from None
    return Scenario.from_dict(data)


# ---------------------------------------------------------------- geometry helpers

def polygon_area(polygon: np.ndarray) -> float:
    """Area of a simple polygon (shoelace)."""
    x, y = polygon[:, 0], polygon[:, 1]
    return 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def convex_overlap(a: np.ndarray, b: np.ndarray, gap: float = 0.0) -> bool:
    """True when two convex polygons come closer than ``gap`` (separating-axis test)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        normals = np.stack([edges[:, 1], -edges[:, 0]], axis=1)
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        pa, pb = a @ normals.T, b @ normals.T
        if np.any((pa.min(0) > pb.max(0) + gap) | (pb.min(0) > pa.max(0) + gap)):
            return False
    return True


def point_in_convex(point: np.ndarray, polygon: np.ndarray, margin: float = 0.0) -> bool:
    """True when the point lies inside the convex CCW polygon, ``margin`` m deep at least."""
    edges = np.roll(polygon, -1, axis=0) - polygon
    rel = point - polygon
    cross = edges[:, 0] * rel[:, 1] - edges[:, 1] * rel[:, 0]
    return bool(np.all(cross / np.linalg.norm(edges, axis=1) >= margin))


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (monotone chain)."""
    pts = sorted(map(tuple, points))

    def half(seq: list) -> list:
        out: list = []
        for p in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (p[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (p[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


# ---------------------------------------------------------------- generator

@dataclass(frozen=True)
class GeneratorConfig:
    """What the generator is asked for (the LoadScenario request and the node parameters)."""

    seed: int = 0
    object_count: int = 6
    fixed_probability: float = 0.1
    inoperable_probability: float = INOPERABLE_PROBABILITY
    target_count: int = 1
    shapes: tuple[str, ...] = SHAPES
    fill_ratio: float = 0.0
    target_placement: str = DEFAULT_TARGET_PLACEMENT
    ee_height_m: float = 0.10
    workspace_min_xy: tuple[float, float] = WORKSPACE_MIN_XY
    workspace_max_xy: tuple[float, float] = WORKSPACE_MAX_XY


def _r(value: float) -> float:
    """Round what the scenario stores, so text output is reproducible and short."""
    return round(float(value), DECIMALS)


def draw_theta(rng: np.random.Generator,
               inoperable_probability: float = INOPERABLE_PROBABILITY,
               operable_range: tuple = OPERABLE_THETA_RANGE) -> tuple[list[float], float]:
    """Theta and mass of a movable object: operable, or inoperable in one component.

    Operable: each component uniform in ``operable_range`` (default OPERABLE_THETA_RANGE, what
    the arm can push; the perception benchmark asks for the estimator's whole range). With
    ``inoperable_probability``, one component (chosen uniformly) is drawn in [1.05, 2] x
    theta_max instead: a movable object the arm must not push (a spring too stiff, a damper
    too strong, friction too high). Mass ~ U(0.3, 2.0) kg, raised to at least c dt / 0.5 so
    that the explicit damping force stays stable at 240 Hz, and to f / (mu_max g) so that the
    friction coefficient mu = f / (m g) stays below mu_max (Bullet clamps combined friction
    at 10).
    """
    theta = [rng.uniform(lo, hi) for lo, hi in operable_range]
    # every draw is made whatever the probability, so that the layout of a seed (positions,
    # shapes, targets) does not depend on inoperable_probability: only theta does
    inoperable = rng.random() < inoperable_probability
    i, factor = int(rng.integers(0, 3)), rng.uniform(1.05, 2.0)
    if inoperable:
        theta[i] = factor * THETA_MAX[i]
    mass = max(rng.uniform(0.3, 2.0), 2.0 * theta[1] * PHYSICS_DT_S,
               theta[2] / (MAX_FRICTION_COEFFICIENT * GRAVITY_M_S2))
    return [_r(t) for t in theta], _r(mass + 10.0 ** -DECIMALS)


def _draw_shape_dims(rng: np.random.Generator, shape: str, scale: float
                     ) -> tuple[list[float], list[list[float]]]:
    """Dimensions of one object, footprint sizes scaled by ``scale``."""
    height = rng.uniform(MIN_HEIGHT_M, MAX_HEIGHT_M)
    if shape == 'box':
        sx, sy = rng.uniform(0.04, 0.11, size=2) * scale
        return [_r(sx), _r(sy), _r(height)], []
    if shape in ('cylinder', 'bottle'):
        radius = rng.uniform(0.025, 0.055) * scale
        return [_r(radius), _r(height)], []
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, size=7))
    radii = rng.uniform(0.025, 0.065, size=7) * scale
    hull = _convex_hull(np.stack([radii * np.cos(angles), radii * np.sin(angles)], axis=1))
    if len(hull) < 3 or polygon_area(hull) < 1e-4:
        hull = np.array([[-0.03, -0.03], [0.03, -0.03], [0.0, 0.03]]) * scale
    hull -= hull.mean(axis=0)
    return [_r(height)], [[_r(x), _r(y)] for x, y in hull]


def _free_of(poly: np.ndarray, placed: list[np.ndarray], lo: np.ndarray, hi: np.ndarray,
             keepout: np.ndarray) -> bool:
    """The footprint fits: inside the workspace, off the arm at home, apart from the others."""
    if np.any(poly.min(0) < lo + WALL_CLEARANCE_M) or np.any(poly.max(0) > hi - WALL_CLEARANCE_M):
        return False
    if convex_overlap(poly, keepout):
        return False
    return not any(convex_overlap(poly, other, OBJECT_GAP_M) for other in placed)


def _draw_object(rng: np.random.Generator, cfg: GeneratorConfig, index: int, shape: str,
                 dims: list[float], vertices: list[list[float]]) -> ObjectSpec:
    """Fixedness, theta, mass and soft contact of one object (placed later)."""
    fixed = bool(rng.random() < cfg.fixed_probability)
    theta, mass = draw_theta(rng, cfg.inoperable_probability)
    if fixed:
        theta = list(THETA_MAX)
    stiffness = _r(math.exp(rng.uniform(math.log(1.5e4), math.log(6e4))))
    return ObjectSpec(id=index, shape=shape, xy=[0.0, 0.0], yaw=0.0, dims=dims,
                      mass_kg=mass, theta=theta, fixed=fixed, vertices=vertices,
                      contact_stiffness=stiffness, contact_damping=_r(0.01 * stiffness))


def _usable_cells(cfg: GeneratorConfig) -> tuple[np.ndarray, list[np.ndarray]]:
    """The grid over the workspace (up to 8 x 8) that lets the objects cover the most area.

    A cell holds one object; unused cells are lost cover and a round object only fills pi/4 of
    the square on its cell's short side, so the grid is chosen by the cover the allowed shapes
    can reach in it. Returns the cell size and the lower corners of the usable cells.
    """
    lo = np.asarray(cfg.workspace_min_xy) + WALL_CLEARANCE_M
    hi = np.asarray(cfg.workspace_max_xy) - WALL_CLEARANCE_M
    keepout = np.asarray(HOME_KEEPOUT)
    best = None
    for cols in range(1, 9):
        for rows in range(1, 9):
            size = (hi - lo) / [cols, rows]
            cells = []
            for row in range(rows):
                for col in range(cols):
                    corner = lo + size * [col, row]
                    box = np.array([corner, corner + [size[0], 0], corner + size,
                                    corner + [0, size[1]]])
                    if not convex_overlap(box, keepout):
                        cells.append(corner)
            if len(cells) < cfg.object_count:
                continue
            room = size - 2.0 * OBJECT_GAP_M
            caps = {'box': float(np.prod(room)), 'cylinder': math.pi / 4 * room.min() ** 2,
                    'bottle': math.pi / 4 * room.min() ** 2,
                    'irregular': 0.5 * room.min() ** 2}
            wanted = cfg.fill_ratio * float(np.prod(hi - lo)) / cfg.object_count
            cover = float(np.mean([min(wanted, caps[s]) for s in cfg.shapes]))
            score = (-round(cover, 6), len(cells))
            if best is None or score < best[0]:
                best = (score, size, cells)
    if best is None:
        raise ScenarioError(f'no grid holds {cfg.object_count} objects off the home shadow')
    return best[1], best[2]


def _fit_in_cell(rng: np.random.Generator, shape: str, area: float, room: np.ndarray
                 ) -> tuple[list[float], list[list[float]], float]:
    """Dimensions (and yaw) of an object of the given footprint area that fits the room."""
    height = rng.uniform(MIN_HEIGHT_M, MAX_HEIGHT_M)
    if shape == 'box':
        side = room * math.sqrt(min(1.0, area / float(np.prod(room))))
        side = np.minimum(side * rng.uniform(0.85, 1.15, size=2), room)
        return [_r(side[0]), _r(side[1]), _r(height)], [], 0.0
    if shape in ('cylinder', 'bottle'):
        radius = min(math.sqrt(area / math.pi), float(room.min()) / 2.0)
        return [_r(radius), _r(height)], [], 0.0
    dims, vertices = _draw_shape_dims(rng, shape, 1.0)
    poly = np.asarray(vertices)
    yaw = rng.uniform(-math.pi, math.pi)
    c, s_ = math.cos(yaw), math.sin(yaw)
    turned = poly @ np.array([[c, -s_], [s_, c]]).T
    extent = turned.max(0) - turned.min(0)
    scale = min(math.sqrt(area / polygon_area(poly)), *(room / extent))
    return dims, [[_r(x * scale), _r(y * scale)] for x, y in poly], yaw


def _place_in_cells(rng: np.random.Generator, cfg: GeneratorConfig) -> list[ObjectSpec]:
    """Dense placement for a requested fill ratio: one object per cell of a jittered grid.

    Random sequential placement jams near 50 % cover; sizing each object to its share of the
    area inside its own cell reaches the paper's dense cabinets (the cap is the shape's fit in
    a square cell: pi/4 for round objects).
    """
    size, cells = _usable_cells(cfg)
    lo, hi = np.asarray(cfg.workspace_min_xy), np.asarray(cfg.workspace_max_xy)
    keepout = np.asarray(HOME_KEEPOUT)
    workspace_area = float(np.prod(hi - lo))
    area = cfg.fill_ratio * workspace_area / cfg.object_count
    order = rng.permutation(len(cells))[:cfg.object_count]
    objects: list[ObjectSpec] = []
    placed: list[np.ndarray] = []
    for index, cell in enumerate(order):
        room = size - 2.0 * OBJECT_GAP_M
        shape = cfg.shapes[int(rng.integers(0, len(cfg.shapes)))]
        for _ in range(8):
            dims, vertices, yaw = _fit_in_cell(rng, shape, area, room)
            obj = _draw_object(rng, cfg, index, shape, dims, vertices)
            obj.yaw = _r(yaw)
            local = obj.footprint(np.zeros(2), obj.yaw)
            slack = np.maximum(room - (local.max(0) - local.min(0)), 0.0)
            corner = np.asarray(cells[cell]) + OBJECT_GAP_M
            xy = corner - local.min(0) + rng.uniform(0.0, 1.0, size=2) * slack
            obj.xy = [_r(v) for v in xy]
            poly = obj.footprint()
            if _free_of(poly, placed, lo, hi, keepout):
                break
            area *= 0.9
        else:
            raise ScenarioError('could not place the objects; lower object_count or fill_ratio')
        objects.append(obj)
        placed.append(poly)
    return objects


def _place_objects(rng: np.random.Generator, cfg: GeneratorConfig, scale: float,
                   attempts: int = 300) -> list[ObjectSpec] | None:
    """Rejection-sample non-overlapping objects; None when one cannot be placed."""
    lo, hi = np.asarray(cfg.workspace_min_xy), np.asarray(cfg.workspace_max_xy)
    keepout = np.asarray(HOME_KEEPOUT)
    objects: list[ObjectSpec] = []
    placed: list[np.ndarray] = []
    for index in range(cfg.object_count):
        shape = cfg.shapes[int(rng.integers(0, len(cfg.shapes)))]
        dims, vertices = _draw_shape_dims(rng, shape, scale)
        obj = _draw_object(rng, cfg, index, shape, dims, vertices)
        for _ in range(attempts):
            obj.xy = [_r(v) for v in rng.uniform(lo, hi)]
            obj.yaw = _r(rng.uniform(-math.pi, math.pi))
            poly = obj.footprint()
            if _free_of(poly, placed, lo, hi, keepout):
                break
        else:
            return None
        objects.append(obj)
        placed.append(obj.footprint())
    return objects


def _draw_targets(rng: np.random.Generator, cfg: GeneratorConfig,
                  objects: list[ObjectSpec]) -> list[list[float]]:
    """1 to 3 targets in the clutter, drawn as ``cfg.target_placement`` says (TARGET_PLACEMENTS).

    Never in a fixed or inoperable object: only a catastrophic push could reach it. Where no
    operable object reaches into the window, 'occupied' puts the target anywhere in it and
    'covered' moves one there (_covering_move).
    """
    lo = np.asarray(cfg.workspace_min_xy) + [TARGET_MARGIN_SIDES_M, TARGET_MARGIN_FRONT_M]
    hi = np.asarray(cfg.workspace_max_xy) - [TARGET_MARGIN_SIDES_M, TARGET_MARGIN_BACK_M]
    # only objects standing where targets may lie: a target clipped from an object beyond the
    # border into it asked for that object to be pushed into the wall (E3 objects_6 seed 2)
    movable = [o for o in objects if o.operable()
               and np.all(np.asarray(o.xy) >= lo) and np.all(np.asarray(o.xy) <= hi)]
    fixed = [o.footprint() for o in objects if not o.operable()]
    targets: list[list[float]] = []
    for _ in range(cfg.target_count):
        point = None
        if cfg.target_placement in ('occupied', 'covered'):
            point = _occupied_point(rng, lo, hi, objects, fixed, targets)
        if point is None and cfg.target_placement == 'covered':
            point = _covering_move(rng, cfg, lo, hi, objects, fixed, targets)
        if point is None:
            point = _mixed_point(rng, lo, hi, movable, fixed, targets)
        targets.append([_r(point[0]), _r(point[1]), _r(cfg.ee_height_m)])
    return targets


def _apart(point: np.ndarray, fixed: list[np.ndarray], targets: list[list[float]]) -> bool:
    """2 cm clear of every fixed or inoperable footprint and 5 cm from the other targets."""
    return not any(point_in_convex(point, f, -0.02) for f in fixed) and all(
        np.linalg.norm(point - np.asarray(t[:2])) > 0.05 for t in targets)


def _mixed_point(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray,
                 movable: list[ObjectSpec], fixed: list[np.ndarray],
                 targets: list[list[float]]) -> np.ndarray:
    """'mixed': an operable object's centre (with TARGET_IN_OBJECT_PROBABILITY), or anywhere."""
    for _ in range(1000):
        if movable and rng.random() < TARGET_IN_OBJECT_PROBABILITY:
            obj = movable[int(rng.integers(0, len(movable)))]
            point = np.asarray(obj.xy) + rng.uniform(-0.01, 0.01, size=2)
        else:
            point = rng.uniform(lo, hi)
        point = np.clip(point, lo, hi)
        if _apart(point, fixed, targets):
            return point
    raise ScenarioError('could not place the targets away from the inoperable objects')


def _occupied_point(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray,
                    objects: list[ObjectSpec], fixed: list[np.ndarray],
                    targets: list[list[float]]) -> np.ndarray | None:
    """'occupied': a uniform point of the window 1 cm inside an operable object, or None."""
    hosts = [o.footprint() for o in objects if o.operable()]
    for _ in range(2000 if hosts else 0):
        point = rng.uniform(lo, hi)
        if any(point_in_convex(point, f, 0.01) for f in hosts) and _apart(point, fixed, targets):
            return point
    return None


def _covering_move(rng: np.random.Generator, cfg: GeneratorConfig, lo: np.ndarray,
                   hi: np.ndarray, objects: list[ObjectSpec], fixed: list[np.ndarray],
                   targets: list[list[float]], attempts: int = 300) -> np.ndarray | None:
    """'covered': move an operable object over a point of the window; the point, or None.

    The object nearest the window's centre goes first (the least change of the layout); it
    keeps its shape and theta, and its new pose is rejection-sampled as _place_objects does,
    the point 1 cm inside its footprint. Only objects that hold no earlier target may move.
    """
    ws_lo, ws_hi = np.asarray(cfg.workspace_min_xy), np.asarray(cfg.workspace_max_xy)
    keepout = np.asarray(HOME_KEEPOUT)
    held = [o for o in objects for t in targets
            if point_in_convex(np.asarray(t[:2]), o.footprint(), 0.0)]
    centre = (lo + hi) / 2.0
    movable = sorted((o for o in objects if o.operable() and o not in held),
                     key=lambda o: float(np.linalg.norm(np.asarray(o.xy) - centre)))
    for obj in movable:
        others = [o.footprint() for o in objects if o is not obj]
        for _ in range(attempts):
            point = rng.uniform(lo, hi)
            xy = point + rng.uniform(-0.01, 0.01, size=2)
            yaw = _r(rng.uniform(-math.pi, math.pi))
            poly = obj.footprint([_r(v) for v in xy], yaw)
            if (point_in_convex(point, poly, 0.01) and _apart(point, fixed, targets)
                    and _free_of(poly, others, ws_lo, ws_hi, keepout)):
                obj.xy, obj.yaw = [_r(v) for v in xy], yaw
                return point
    return None


def generate(cfg: GeneratorConfig) -> Scenario:
    """A random cabinet from a seed: same config, same scenario (byte for byte)."""
    if not 1 <= cfg.object_count <= 15:
        raise ScenarioError(f'object_count must be 1 to 15, got {cfg.object_count}')
    if not 1 <= cfg.target_count <= 3:
        raise ScenarioError(f'target_count must be 1 to 3, got {cfg.target_count}')
    if not all(0.0 <= v <= 1.0 for v in (cfg.fixed_probability, cfg.inoperable_probability,
                                           cfg.fill_ratio)):
        raise ScenarioError('fixed_probability, inoperable_probability and fill_ratio must lie '
                            'in [0, 1]')
    if cfg.target_placement not in TARGET_PLACEMENTS:
        raise ScenarioError(f"target_placement must be one of {TARGET_PLACEMENTS}, got "
                            f"'{cfg.target_placement}'")
    shapes = tuple(cfg.shapes) or SHAPES
    bad = [s for s in shapes if s not in SHAPES]
    if bad:
        raise ScenarioError(f'unknown shapes {bad}; allowed: {SHAPES}')
    cfg = GeneratorConfig(**{**asdict(cfg), 'shapes': shapes})
    rng = np.random.default_rng(cfg.seed)
    if cfg.fill_ratio > 0.0:
        objects = _place_in_cells(rng, cfg)
    else:
        objects, scale = None, 1.0
        while objects is None:
            objects = _place_objects(rng, cfg, scale)
            scale *= 0.95
            if scale < 0.3:
                raise ScenarioError('could not place the objects; lower object_count')
    targets = _draw_targets(rng, cfg, objects)
    return Scenario(seed=int(cfg.seed), name=f'generated-{cfg.seed}',
                    workspace_min_xy=[_r(v) for v in cfg.workspace_min_xy],
                    workspace_max_xy=[_r(v) for v in cfg.workspace_max_xy],
                    objects=objects, targets=targets,
                    fixed_probability=_r(cfg.fixed_probability),
                    inoperable_probability=_r(cfg.inoperable_probability),
                    fill_ratio=_r(cfg.fill_ratio), shapes=list(shapes),
                    target_placement=cfg.target_placement)
