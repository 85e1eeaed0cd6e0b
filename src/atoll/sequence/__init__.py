"""Camera paths rendered in time: path files (path.py), the chunk rule that keeps frames identical
however a range is split (plan.py), the resumable driver (run.py), Ray (ray_pool.py), video."""
