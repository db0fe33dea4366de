"""Fuzz target: BVH: the hierarchy, channels and motion."""

from target import main

if __name__ == "__main__":
    main("bvh")
