"""Tests of the layer rules between nesycr's packages."""
