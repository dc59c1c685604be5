"""sca: real-time self-collision avoidance for humanoids.

Python bindings of the C++ library (the compiled part is ``sca._sca``):
robots and kinematics (``load_robot``), distance backends (``Backend``), the
closed control loop (``Loop``), batches (``run_batch``, ``run_random``) and the
modelling commands (``fit``, ``pairs``). Arrays go in and out as NumPy arrays;
bad input raises ``InputError`` (a ``ValueError``) with the C++ one-line message.
"""
from ._sca import (  # noqa: F401
    Backend,
    InputError,
    Loop,
    Robot,
    __version__,
    _reference_min_distances,
    _reference_steps,
    backend_names,
    controller_names,
    default_params,
    fit,
    load_robot,
    pairs,
    preset_names,
    run_batch,
    run_random,
)

__all__ = [
    "Backend",
    "InputError",
    "Loop",
    "Robot",
    "backend_names",
    "controller_names",
    "default_params",
    "fit",
    "load_robot",
    "pairs",
    "preset_names",
    "run_batch",
    "run_random",
]
