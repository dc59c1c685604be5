"""Type stubs of the sca Python module (bindings of the C++ library)."""
from typing import Any, Dict, List, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
LinkRef = Union[str, int]

class InputError(ValueError):
    """Bad input: the C++ library's one-line message (InputError, ModelError, LoadError, invalid_argument)."""

class Primitives(TypedDict):
    p0: FloatArray  # (N, 3), link frame
    p1: FloatArray  # (N, 3), link frame
    radius: FloatArray  # (N,)
    link: IntArray  # (N,)
    name: npt.NDArray[np.str_]  # (N,)

class PairEntry(TypedDict):
    link_a: int
    link_b: int
    prim_a: int
    prim_b: int
    layer: str  # "coarse" or "fine"
    distance: float
    p_a: FloatArray
    p_b: FloatArray
    normal: FloatArray

class Report(TypedDict):
    link_a: IntArray  # (M,)
    link_b: IntArray
    prim_a: IntArray
    prim_b: IntArray
    layer: npt.NDArray[np.int8]  # 0 coarse, 1 fine
    distance: FloatArray  # (M,)
    p_a: FloatArray  # (M, 3) world
    p_b: FloatArray  # (M, 3) world
    normal: FloatArray  # (M, 3), unit, a -> b
    has_min: bool
    min_distance: float  # inf when no pair is in range
    min_pair: Optional[Tuple[str, str]]
    min: Optional[PairEntry]
    coarse_pairs_checked: int
    fine_pairs_checked: int

class Diagnostics(TypedDict):
    zone: str  # "free", "warning", "yellow", "red"
    has_pair: bool
    link_a: Optional[str]
    link_b: Optional[str]
    closest_pair: Optional[Tuple[str, str]]
    min_distance: float
    p: FloatArray  # (3,)
    virtual_force: FloatArray  # (3,)
    q_centre: FloatArray  # (nq,)
    interval_lo: FloatArray  # (n_eff, 3)
    interval_hi: FloatArray  # (n_eff, 3)
    walking: bool
    emergency_stop: bool
    nan_replaced: int

class Robot:
    """A robot model (control::RobotDescription)."""
    @property
    def name(self) -> str: ...
    @property
    def folder(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def lower(self) -> FloatArray: ...
    @property
    def upper(self) -> FloatArray: ...
    @property
    def velocity_limits(self) -> FloatArray: ...
    @property
    def rest_posture(self) -> FloatArray: ...
    @property
    def effector_names(self) -> List[str]: ...
    @property
    def effector_links(self) -> IntArray: ...
    @property
    def link_names(self) -> List[str]: ...
    @property
    def walking_joints(self) -> IntArray: ...
    @property
    def locked_joints(self) -> IntArray: ...
    @property
    def chains(self) -> Dict[str, IntArray]: ...
    @property
    def allowed_pairs(self) -> IntArray: ...  # (M, 2)
    @property
    def coarse(self) -> Primitives: ...
    @property
    def fine(self) -> Primitives: ...
    @property
    def notes(self) -> List[str]: ...
    def link_index(self, link: LinkRef) -> int: ...
    def forward_kinematics(self, q: ArrayLike) -> FloatArray:
        """(n_links, 4, 4) link poses X_WL."""
    def point_jacobian(self, q: ArrayLike, link: LinkRef, point_W: ArrayLike) -> FloatArray:
        """(3, nq) Jacobian of a world point fixed on link."""
    def geometric_jacobian(self, q: ArrayLike, link: LinkRef) -> FloatArray:
        """(6, nq) geometric Jacobian of link's origin."""

def load_robot(folder: str, srdf: str = "") -> Robot:
    """Loads a model folder or robot.yaml (InputError on bad input)."""

def backend_names() -> List[str]: ...
def controller_names() -> List[str]: ...
def preset_names() -> List[str]: ...
def default_params() -> Dict[str, float]: ...

class Backend:
    """A distance backend (collision::makeBackend)."""
    def __init__(self, robot: Robot, name: str = "ssl", query_radius: float = 0.2, warning_zone: float = 0.1) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def robot(self) -> Robot: ...
    def query(self, q: ArrayLike) -> Report: ...
    def min_distances(self, Q: ArrayLike) -> FloatArray:
        """(N,) closest distances of the postures Q (N, nq), one C++ loop, GIL released."""

def _reference_min_distances(backend: Backend, Q: ArrayLike) -> Tuple[FloatArray, float]: ...

class Loop:
    """The closed control step (sca::loop::Loop) with the kinematic plant."""
    def __init__(
        self,
        robot: Robot,
        controller: str = "nullspace-task-interval",
        backend: str = "ssl",
        params: Dict[str, float] = ...,
        preset: str = "",
        dt: float = 0.005,
        query_radius: float = 0.2,
    ) -> None: ...
    def reset(self, q: Optional[ArrayLike] = None) -> None: ...
    def set_target(self, effector: LinkRef, xyz: ArrayLike) -> None: ...
    def clear_target(self, effector: LinkRef) -> None: ...
    def tick(self, q_measured: ArrayLike) -> FloatArray: ...
    def step(self, n: int = 1) -> None: ...
    def observe(self) -> None: ...
    def position_command(self) -> FloatArray: ...
    def effector_position(self, effector: LinkRef) -> FloatArray: ...
    @property
    def q(self) -> FloatArray: ...
    @property
    def qdot(self) -> FloatArray: ...
    @property
    def qvel(self) -> FloatArray: ...
    @property
    def dt(self) -> float: ...
    @property
    def controller(self) -> str: ...
    @property
    def backend(self) -> str: ...
    @property
    def params(self) -> Dict[str, float]: ...
    @property
    def robot(self) -> Robot: ...
    @property
    def targets(self) -> Tuple[npt.NDArray[np.bool_], FloatArray]: ...
    @property
    def diagnostics(self) -> Diagnostics: ...
    @property
    def report(self) -> Report: ...
    @property
    def nan_replaced(self) -> int: ...
    @property
    def limit_violations(self) -> int: ...

def _reference_steps(loop: Loop, n: int) -> float: ...

def run_batch(
    target_file: str,
    threads: int = 0,
    controller: str = "",
    backend: str = "",
    preset: str = "",
    params: Dict[str, float] = ...,
) -> Tuple[Dict[str, Any], np.ndarray]:
    """(summary.json as a dict, structured array with the episodes.csv columns)."""

def run_random(
    robot_folder: str,
    n: int,
    seed: int = 1,
    threads: int = 0,
    clearance: float = -1.0,
    duration: float = 0.0,
    controller: str = "",
    backend: str = "",
    preset: str = "",
    params: Dict[str, float] = ...,
) -> Tuple[Dict[str, Any], np.ndarray]: ...

def fit(
    urdf: str,
    out_yaml: str,
    package_paths: Sequence[str] = ...,
    pairs: bool = False,
    manifest: bool = False,
    max_fine: int = 4,
    virtual_base: bool = False,
    up_axis: str = "auto",
) -> str:
    """`sca fit`; returns its report text."""

def pairs(
    model_folder: str,
    out_srdf: str,
    samples: int = 1000,
    seed: int = 1,
    drop_never: bool = False,
    never_margin: float = 0.05,
) -> str:
    """`sca pairs`; returns its report text."""
