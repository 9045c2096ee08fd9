"""Make ``import paip_planner`` find the installed package inside these tests.

pytest's importlib mode names this folder's modules ``paip_planner.test.*`` and registers the
source folder /work/main/paip_planner (no __init__.py) as a namespace package ``paip_planner``,
which hides the real package. Put the real one back before any test module imports it.
"""
import importlib
import sys

_fake = sys.modules.pop('paip_planner', None)
_real = importlib.import_module('paip_planner')
if _fake is not None and getattr(_real, '__file__', None) is None:  # still the namespace
    sys.modules['paip_planner'] = _fake
