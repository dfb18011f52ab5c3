# tests of core/camera
