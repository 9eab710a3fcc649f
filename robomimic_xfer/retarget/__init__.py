"""Replay raw motions on their robot (processing) and retarget them to other robots (mask, ik)."""
