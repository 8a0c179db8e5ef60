"""Test settings shared by every test file."""

from hypothesis import settings

settings.register_profile("default", max_examples=30)
settings.register_profile("thorough", max_examples=500)
settings.load_profile("default")
