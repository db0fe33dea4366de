"""Fuzz target: glTF JSON (.gltf): the document, its schema checks, embedded and side-file buffers."""

from target import main

if __name__ == "__main__":
    main("gltf")
