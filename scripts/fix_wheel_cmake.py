"""Point the ROS 2 wheels' exported CMake targets at this interpreter's include folders.

The PyPI wheels of ROS 2 Jazzy were built in a manylinux container, and about twenty
``*__rosidl_generator_pyExport.cmake`` files under the venv's ``share/`` still name that
container's Python and NumPy include folders. CMake refuses imported targets whose include
folders do not exist, so building any interface package (paip_msgs) fails until they are
rewritten (see shared/notes/ros2-from-pypi.md, item 3). Only files inside the given prefix are
touched, so a real /opt/ros install is never affected. Running it twice is harmless.
"""
import argparse
import pathlib
import re
import sys
import sysconfig

import numpy

BUILD_HOST_PYTHON_INCLUDE = re.compile(r'/opt/python/cp3\d+-cp3\d+/include/python3\.\d+')
BUILD_HOST_NUMPY_INCLUDE = re.compile(
    r'/opt/python/cp3\d+-cp3\d+/lib/python3\.\d+/site-packages/numpy/_core/include')


def rewrite(text: str) -> str:
    """Return the CMake text with the build host's include folders replaced by ours."""
    text = BUILD_HOST_NUMPY_INCLUDE.sub(numpy.get_include(), text)
    return BUILD_HOST_PYTHON_INCLUDE.sub(sysconfig.get_paths()['include'], text)


def main() -> int:
    """Rewrite every exported target file under the prefix; report how many changed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('prefix', type=pathlib.Path, help='the venv prefix holding share/')
    args = parser.parse_args()
    changed = 0
    for path in (args.prefix / 'share').glob('*/cmake/*Export*.cmake'):
        text = path.read_text()
        fixed = rewrite(text)
        if fixed != text:
            path.write_text(fixed)
            changed += 1
    print(f'fix_wheel_cmake: rewrote {changed} exported CMake target files under {args.prefix}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
