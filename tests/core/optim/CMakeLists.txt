# tests for core/optim
