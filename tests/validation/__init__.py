"""Tests of the cross-model validation package."""
