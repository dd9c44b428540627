"""Build configuration beyond pyproject.toml: the optional compiled number kernel.

``slitflow.io.dump._numkernel`` (``slitflow/io/dump/_numkernel.c``, plain C API, no numpy
headers) is compiled when slitflow is installed. It is optional: without a C compiler the install
still succeeds and the dump reader uses pandas, with the same results
(``slitflow/io/dump/numkernel.py``).
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("slitflow.io.dump._numkernel", ["slitflow/io/dump/_numkernel.c"],
                             optional=True)])
