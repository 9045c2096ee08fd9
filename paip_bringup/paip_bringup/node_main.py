"""Run a PaiP node the way every executable of the project does.

One entry point for all nodes, so that Ctrl-C and SIGTERM end every node without a traceback
(rclpy turns SIGTERM into ExternalShutdownException) and a refused parameter ends it with one
clear line and exit status 2 instead of a stack trace.
"""
from __future__ import annotations

import signal
import sys
from collections.abc import Callable, Sequence

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from paip_bringup.params import ParameterError

EXIT_BAD_PARAMETER = 2


def run_node(make_node: Callable[[], Node], args: Sequence[str] | None = None,
             executor_factory: Callable[[], Executor] = SingleThreadedExecutor) -> int:
    """Initialise rclpy, build and spin the node until shutdown, clean up; return the exit code."""
    # Ctrl-C ends the node as SIGTERM does: rclpy's handler shuts the context down and spin
    # ends with ExternalShutdownException. Python's own SIGINT handler, which rclpy's chains
    # to, would also raise KeyboardInterrupt wherever the interpreter stood; once that was
    # inside rclpy's Task.__init__, and the half-built Task printed an AttributeError traceback
    # at exit (test_harness::test_paip_run_starts_an_installed_node, CI of 2026-12-24).
    signal.signal(signal.SIGINT, lambda *_: None)
    try:
        rclpy.init(args=list(args) if args is not None else sys.argv)
    except RCLError as error:  # e.g. an unreadable --params-file: say so, no stack trace
        rclpy.logging.get_logger('paip').fatal(f'cannot start: {error}'.splitlines()[0])
        return EXIT_BAD_PARAMETER
    node = None
    try:
        node = make_node()
        executor = executor_factory()
        executor.add_node(node)
        executor.spin()
    except ParameterError as error:
        logger = node.get_logger() if node is not None else rclpy.logging.get_logger('paip')
        logger.fatal(str(error))
        return EXIT_BAD_PARAMETER
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        if rclpy.ok():
            raise
        # A callback raced the shutdown that Ctrl-C or SIGTERM started (for example, it
        # published on the context that had just closed): the node is stopping, not failing.
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if callable(close):
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()
    return 0
