"""Tests of the nesycr package."""
