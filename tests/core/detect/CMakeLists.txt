# tests of core/detect
