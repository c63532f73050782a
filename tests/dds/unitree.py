"""Imports Unitree's Go2 SDK (`unitree_sdk2py`) as published.

Its ``__init__`` imports a ``b2`` package that the wheel does not ship;
an empty module stands in for it, registered before the import, so the
rest of the SDK (its IDL, channels, rpc client and server) loads as is.
"""

import sys
import types

sys.modules.setdefault("unitree_sdk2py.b2", types.ModuleType("unitree_sdk2py.b2"))

import unitree_sdk2py  # noqa: E402,F401  (after the stand-in module)
