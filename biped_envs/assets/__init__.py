"""MJCF assets authored for biped-envs (see each file's header for its sources)."""
