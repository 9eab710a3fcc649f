"""The evaluation harness: a fixed protocol, metrics, the open-loop baseline, JSON results."""

from .harness import evaluate_open_loop, evaluate_run, write_result
from .protocol import EvalProtocol, load_protocol

__all__ = ["EvalProtocol", "evaluate_open_loop", "evaluate_run", "load_protocol", "write_result"]
