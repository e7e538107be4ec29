"""The shipped sweeps (package data): YAML files addressable by name, e.g. ``lpmsm sweep fig6-stability-map``."""
