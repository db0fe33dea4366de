"""Fuzz target: binary glTF (.glb): the container's chunks, then the glTF reader."""

from target import main

if __name__ == "__main__":
    main("glb")
