"""The compiled part of the build; everything else is in pyproject.toml.

``lts._adjacency`` (a C extension, the Python headers and a C compiler
needed) speeds up ``lts.compile`` on networkx worlds and the dictionaries of
``reversibility.classify``. It is optional: where it cannot be built the
install still succeeds and the same results come from pure Python, slower.
``lts._explore`` (the same conditions, and as optional) holds the inner
loops of ``lts.explore`` and ``lts.explore_arrays``.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension("lts._adjacency", sources=["lts/_adjacency.c"], optional=True),
        Extension("lts._explore", sources=["lts/_explore.c"], optional=True),
    ]
)
