"""Test-folder set-up: the real paip_control package and this folder's helper modules.

pytest's importlib mode registers the source folder /work/main/paip_control (no __init__.py)
as a namespace package ``paip_control`` that hides the installed one; put the real one back
(as paip_perception/test/conftest.py does), and make ``control_sim`` importable.
"""
import importlib
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
_fake = sys.modules.pop('paip_control', None)
_real = importlib.import_module('paip_control')
if _fake is not None and getattr(_real, '__file__', None) is None:
    sys.modules['paip_control'] = _fake
