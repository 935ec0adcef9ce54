"""Tests of the policy runner."""
