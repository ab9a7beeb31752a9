"""The sotlang grammar (``sotlang.lark``), shipped as package data."""
