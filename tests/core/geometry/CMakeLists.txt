# tests for core/geometry
