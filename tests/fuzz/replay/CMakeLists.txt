# tests for fuzz/replay
