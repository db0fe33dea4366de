"""Fuzz target: DirectX .x: text, binary (32- and 64-bit floats) and MSZIP-compressed, one reader."""

from target import main

if __name__ == "__main__":
    main("x")
