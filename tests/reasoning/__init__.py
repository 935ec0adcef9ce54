"""Tests of the reasoning layer."""
