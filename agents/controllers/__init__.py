"""Model-based controllers."""
