"""The shipped scenarios (package data): YAML files addressable by name, e.g. ``lpmsm run fig7d-proposed``."""
