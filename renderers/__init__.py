"""Renderers: everything that turns engine output into a file (see DESIGN.md)."""
