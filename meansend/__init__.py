"""meansend: learning preconditions of means-end actions from relational histogram features."""

__version__ = "0.1.0"
