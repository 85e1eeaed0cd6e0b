"""One package per technique: pass.py and its .wgsl files. Passes meet only through the graph."""
