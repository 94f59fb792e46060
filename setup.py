"""The compiled part of the build; everything else is in pyproject.toml.

``lts._adjacency`` (a C extension, the Python headers and a C compiler
needed) speeds up ``lts.compile`` on networkx worlds and the dictionaries of
``reversibility.classify``; ``lts._autparse`` parses the transition lines of
``.aut`` files for ``lts.read_aut``; ``lts._explore`` holds the inner loops of
``lts.explore`` and ``lts.explore_arrays``; ``reversibility._ec`` finds the
maximal end components that strong-cyclic classification and the probability
solvers decompose a world into; ``reversibility.probability._gs`` sweeps the
probability solvers' sound bounds (Gauss-Seidel). Each is optional: where one
cannot be built the install still succeeds and the same results come from its
pure-Python (or numpy) twin, slower (without ``_gs``, the solvers sweep by
numpy, Jacobi's way).
"""

import sys

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension("lts._adjacency", sources=["lts/_adjacency.c"], optional=True),
        Extension("lts._autparse", sources=["lts/_autparse.c"], optional=True),
        Extension(
            "reversibility._ec",
            sources=["reversibility/_ec.c"],
            depends=["reversibility/_buffers.h"],
            optional=True,
        ),
        Extension("lts._explore", sources=["lts/_explore.c"], optional=True),
        Extension(
            "reversibility.probability._gs",
            sources=["reversibility/probability/_gs.c"],
            depends=["reversibility/_buffers.h"],
            # Its numpy twin repeats its float operations one for one: no fused multiply-adds.
            extra_compile_args=[] if sys.platform == "win32" else ["-ffp-contract=off"],
            optional=True,
        ),
    ]
)
