"""Make ``import paip_sim_bridge`` find the installed package inside these tests.

pytest's importlib mode names this folder's modules ``paip_sim_bridge.test.*`` and registers
the source folder /work/main/paip_sim_bridge (no __init__.py) as a namespace package
``paip_sim_bridge``, which hides the real package. Put the real one back before any test
module imports it (same fix as paip_perception/test/conftest.py).
"""
import importlib
import sys

_fake = sys.modules.pop('paip_sim_bridge', None)
_real = importlib.import_module('paip_sim_bridge')
if _fake is not None and getattr(_real, '__file__', None) is None:  # still the namespace
    sys.modules['paip_sim_bridge'] = _fake
