"""raster.primitives refuse sizes beyond raster's limits before allocating anything: the face limit
(limits.MAX_FACES, the 195,225,786 of docs/errors-and-limits.md) and the memory the system has available."""

import tracemalloc

import pytest

import raster.model.primitives
from raster import MeshError, primitives
from raster.pipeline.limits import MAX_FACES

OVER_LIMIT = [  # the examples, then each count argument of each primitive, alone and in product
    (primitives.plane, dict(divisions=(100000, 100000)),
     r"plane divisions\[0\] 100000 and divisions\[1\] 100000 make 20,000,000,000 faces; at most 195,225,786"),
    (primitives.torus, dict(major_segments=10**5, minor_segments=10**5),
     r"torus major_segments 100000 and minor_segments 100000 make 20,000,000,000 faces"),
    (primitives.uv_sphere, dict(rings=10**5, segments=10**5), r"uv_sphere rings 100000 and segments 100000 make "),
    (primitives.plane, dict(divisions=(9223372036854775807, 1)),
     r"plane divisions\[0\] must be at most [\d,]+.*; got 9223372036854775807"),
    (primitives.plane, dict(divisions=(1, MAX_FACES + 1)), r"plane divisions\[1\] must be at most 195,225,786"),
    (primitives.plane, dict(divisions=(1, MAX_FACES // 2 + 1)), r"make 195,225,788 faces; at most 195,225,786"),
    (primitives.torus, dict(major_segments=MAX_FACES + 1), r"torus major_segments must be at most 195,225,786"),
    (primitives.torus, dict(minor_segments=2**62), r"torus minor_segments must be at most"),
    (primitives.uv_sphere, dict(rings=MAX_FACES + 1), r"uv_sphere rings must be at most"),
    (primitives.uv_sphere, dict(segments=10**12), r"uv_sphere segments must be at most"),
    (primitives.icosphere, dict(subdivisions=10), r"icosphere subdivisions must be <= 9"),
    (primitives.tetra_sphere, dict(subdivisions=2**63), r"tetra_sphere subdivisions must be (<= 10|at most)"),
]


@pytest.mark.parametrize("function, arguments, message", OVER_LIMIT)
def test_sizes_over_the_face_limit_are_refused_before_allocating(function, arguments, message):
    tracemalloc.start()
    try:
        with pytest.raises(MeshError, match=message):
            function(**arguments)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 2**20, f"{peak:,} bytes allocated before the error"


@pytest.mark.parametrize("function, arguments, faces", [
    (primitives.plane, dict(divisions=(300, 200)), 120000),
    (primitives.torus, dict(major_segments=300, minor_segments=200), 120000),
    (primitives.uv_sphere, dict(rings=201, segments=300), 120000),
])
def test_sizes_the_memory_cannot_build_are_refused_and_others_built(monkeypatch, function, arguments, faces):
    assert len(function(**arguments).faces) == faces  # the counts _check_size computes are the real ones
    monkeypatch.setattr(raster.primitives, "available_memory", lambda: faces * 100)
    with pytest.raises(MeshError, match=f"make {faces:,} faces, which need about {faces * 400:,} bytes to build, "
                                        f"but only {faces * 100:,} bytes of memory are available"):
        function(**arguments)
    monkeypatch.setattr(raster.primitives, "available_memory", lambda: None)  # unknown: no memory check
    assert len(function(**arguments).faces) == faces


@pytest.mark.parametrize("function, arguments", [
    (primitives.torus, dict(major_radius=10**400)), (primitives.torus, dict(minor_radius=-10**400)),
    (primitives.box, dict(size=(10**400, 1, 1))), (primitives.plane, dict(size=(1, 10**400))),
    (primitives.plane, dict(divisions=(10**400, 1))), (primitives.uv_sphere, dict(rings=10**400)),
    (primitives.uv_sphere, dict(segments=10**5000)), (primitives.torus, dict(major_segments=-10**400)),
    (primitives.icosphere, dict(subdivisions=10**400)), (primitives.tetra_sphere, dict(subdivisions=10**400)),
])
def test_python_big_integers_are_mesh_errors(function, arguments):
    # (the reals rely on raster.validate's converters refusing integers beyond the float range)
    with pytest.raises(MeshError, match=f"{function.__name__} {next(iter(arguments))}"):
        function(**arguments)
