"""The evaluation harness: a fixed protocol, metrics, the open-loop baseline, JSON results."""

from .harness import evaluate_open_loop, evaluate_run
from .protocol import EvalProtocol, load_protocol
from .result import EvalResult

__all__ = ["EvalProtocol", "EvalResult", "evaluate_open_loop", "evaluate_run", "load_protocol"]
