# tests for collision
