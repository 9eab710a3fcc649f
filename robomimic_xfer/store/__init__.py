"""The Parquet motion store."""

from .motion_store import DEFAULT_STORE, STORE_ENV, MotionStore, resolve_store_path

__all__ = ["DEFAULT_STORE", "STORE_ENV", "MotionStore", "resolve_store_path"]
