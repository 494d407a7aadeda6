"""isomatch: isometry-invariant matching and retrieval of 3D shapes.

Python bindings of the isomatch C++ library (Ruggeri, Patane, Spagnuolo, Saupe, "Spectral-Driven
Isometry-Invariant Matching of 3D Shapes"): numpy arrays in and out, the library's errors as
Python exceptions with the same messages, the GIL released during every long computation.

    import isomatch
    a = isomatch.describe(isomatch.read_mesh("cat0.off"))
    b = isomatch.describe(isomatch.read_mesh("cat1.off"))
    isomatch.dissimilarity(a, b, method="bgm")

Descriptor parameters are keywords named and defaulted as the library's descriptor parameters
(number_of_reference_points, histogram_bins, sampling_strategy, ...: the members of
Descriptor_parameters, the C++ named parameters, the database manifest's keys;
isomatch.descriptor_parameters() lists them). isomatch.distributed indexes a collection on a
Dask cluster.
"""

import inspect as _inspect

from . import _isomatch
from ._isomatch import (  # noqa: F401  (the public API)
    Database,
    Descriptor,
    Error,
    Esig,
    CriticalPoints,
    InputError,
    InvalidMeshError,
    Mesh,
    MeshReport,
    ParameterError,
    SolverError,
    build_esig,
    correspondence,
    critical_points,
    descriptor_parameters,
    dissimilarity,
    evaluate,
    load_descriptor,
    mesh_name_from_path,
    read_mesh,
    read_point_cloud,
    set_thread_limit,
    spectrum,
    thread_limit,
    __version__,
)


def describe(mesh, **parameters):
    return _isomatch.describe(mesh, **parameters)


# help(isomatch.describe) and editors show every descriptor keyword with its type and default, from
# the library's parameter list.
describe.__doc__ = _isomatch.describe.__doc__
describe.__signature__ = _inspect.Signature(
    [_inspect.Parameter("mesh", _inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    + [_inspect.Parameter(name, _inspect.Parameter.KEYWORD_ONLY, default=default, annotation=type(default))
       for name, default in descriptor_parameters().items()])
