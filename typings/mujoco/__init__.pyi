# MuJoCo's Python bindings are compiled (pybind11) and ship no stubs, so pyright cannot see
# their names; this stub lets every attribute of the package through as Any.
from typing import Any

def __getattr__(name: str) -> Any: ...
