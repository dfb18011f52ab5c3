# tests for apps
