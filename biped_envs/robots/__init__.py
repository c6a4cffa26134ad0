"""Platforms: frozen RobotSpecs and model builders (MjSpec edits of the MJCF assets)."""
