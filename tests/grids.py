"""A planning task of any size for the planner tests: a grid of places in their trivial domain,
slow to translate when wide."""

from __future__ import annotations


def grid_problem(width: int) -> str:
    """Return a trivial-domain problem: a width x width grid, from one corner to the other
    (slow to translate when wide)."""
    places = [f"p{x}-{y}" for x in range(width) for y in range(width)]
    nav = []
    for x in range(width):
        for y in range(width):
            for dx, dy in ((1, 0), (0, 1)):
                if x + dx < width and y + dy < width:
                    a, b = f"p{x}-{y}", f"p{x + dx}-{y + dy}"
                    nav += [f"(nav {a} {b})", f"(nav {b} {a})"]
    return (
        f"(define (problem grid) (:domain trivial) (:objects {' '.join(places)} - place)"
        f" (:init (robot-at p0-0) {' '.join(nav)}) (:goal (robot-at p{width - 1}-{width - 1})))"
    )
