"""Dynamics models for mdoc: declared in CasADi, run as generated pure JAX.

>>> import dynamics
>>> model = dynamics.get("unicycle", dt=0.05)
>>> x_next, A, B = model.step_with_jacobians(x, u)

``import dynamics`` never imports CasADi; declaring a new model does. See the
README, "A custom model in about 20 lines", docs/design.md, "Dynamics models",
and ``docs/architecture.md``.
"""

from dynamics._meta import ModelMeta
from dynamics._model import Model
from dynamics._registry import (
    ENTRY_POINT_GROUP,
    Registry,
    available,
    describe,
    get,
    load_plugin,
    meta,
    register,
    source,
)
from dynamics._spec import DEFAULT_DT, INTEGRATORS, ModelSpec
from dynamics.errors import (
    DuplicateModelError,
    DynamicsError,
    InvalidModelError,
    InvalidParameterError,
    PluginError,
    UnknownModelError,
    UnknownNameError,
    UnknownParameterError,
    UnsupportedOperationError,
)

__all__ = [
    "DEFAULT_DT",
    "ENTRY_POINT_GROUP",
    "INTEGRATORS",
    "DuplicateModelError",
    "DynamicsError",
    "InvalidModelError",
    "InvalidParameterError",
    "Model",
    "ModelMeta",
    "ModelSpec",
    "PluginError",
    "Registry",
    "UnknownModelError",
    "UnknownNameError",
    "UnknownParameterError",
    "UnsupportedOperationError",
    "available",
    "describe",
    "get",
    "load_plugin",
    "meta",
    "register",
    "source",
]
