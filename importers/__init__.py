"""Importers: everything that turns an outside format into a Scene (see DESIGN.md)."""
