#!/usr/bin/env python3
"""poise benchmarks: one entry point for every figure.

    python bench/run.py [NAME ...] [--json]

Uses the installed `poise` package and builds nothing. Each figure prints one
JSON line with at least `name`, `median_us`, `p99_us`, `n`; where a peer
computes the same quantity (Pinocchio's or MuJoCo's own Python bindings), the
line also carries the peer's median and the ratio, measured in the same run.
Figures are registered by the modules `bench/figures_*.py`, each exposing
`FIGURES = {name: callable() -> dict}`.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent


def load_figures() -> dict:
    figures: dict = {}
    for path in sorted(HERE.glob("figures_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        for name, fn in module.FIGURES.items():
            if name in figures:
                raise RuntimeError(f"benchmark figure {name!r} registered twice")
            figures[name] = fn
    return figures


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("names", nargs="*", help="figures to run (default: all); a prefix such as 'dynamics' selects a group")
    parser.add_argument("--json", action="store_true", help="print only the JSON lines (no header)")
    parser.add_argument("--list", action="store_true", help="list the figure names and exit")
    args = parser.parse_args(argv)

    figures = load_figures()
    if args.list:
        print("\n".join(figures))
        return 0
    selected = list(figures)
    if args.names:
        selected = [n for n in figures if any(n == s or n.startswith(s + ".") for s in args.names)]
        unknown = [s for s in args.names if not any(n == s or n.startswith(s + ".") for n in figures)]
        if unknown:
            print(f"unknown figure(s): {', '.join(unknown)}; known: {', '.join(figures)}", file=sys.stderr)
            return 2
    if not args.json:
        print(f"# poise benchmarks: {len(selected)} figure(s); times in microseconds", file=sys.stderr)
    for name in selected:
        result = {"name": name}
        result.update(figures[name]())
        print(json.dumps(result), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
