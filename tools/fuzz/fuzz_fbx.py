"""Fuzz target: FBX through its worker process (ufbx in a child; the parent decodes and builds the model)."""

from target import main

if __name__ == "__main__":
    main("fbx")
