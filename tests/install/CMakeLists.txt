# tests for install
