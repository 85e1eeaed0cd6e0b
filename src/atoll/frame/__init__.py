"""The frame: its passes in order (frame.py) and the per-frame uniforms (uniforms.py)."""
