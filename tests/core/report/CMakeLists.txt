# tests for core/report
