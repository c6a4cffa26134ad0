"""Policies and controllers for biped-envs (controllers, RL agents)."""
