# tests for core/synthetic
