"""Make ``import paip_mapping`` find the installed package inside these tests.

pytest's importlib mode names this folder's modules ``paip_mapping.test.*`` and registers the
source folder /work/main/paip_mapping (no __init__.py) as a namespace package ``paip_mapping``,
which hides the real package. Put the real one back before any test module imports it (same fix
as paip_planner/test/conftest.py).
"""
import importlib
import sys

_fake = sys.modules.pop('paip_mapping', None)
_real = importlib.import_module('paip_mapping')
if _fake is not None and getattr(_real, '__file__', None) is None:  # still the namespace
    sys.modules['paip_mapping'] = _fake
