"""Bringing the formation system up: the launch generator and the one-process robot side."""
