"""Tests of the env layer."""
