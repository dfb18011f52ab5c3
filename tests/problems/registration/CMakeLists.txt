# tests for problems/registration
