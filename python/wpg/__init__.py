"""wpg: model-free policy-gradient learning on physical rigs, from Python.

The C++ library (header-only, on Eigen) bound with pybind11; docs/python.md lists what is bound.
"""

import sys as _sys

from wpg._wpg import *  # noqa: F401,F403
from wpg._wpg import __doc__ as _cpp_doc, snr  # noqa: F401

_sys.modules["wpg.snr"] = snr  # so that `import wpg.snr` and `from wpg.snr import ...` work
