"""Scene data and its CPU generation (numpy): camera, sun, terrain."""
