"""The errors meansend reports to its users as one line, never as a traceback."""


class MeansendError(Exception):
    """A problem of the user's input or artifacts: printed as one line, exit status 2."""


class ConfigError(MeansendError):
    """A params value of the wrong type or range, or an unknown key; the message names the key."""


class ArtifactError(MeansendError):
    """A missing, truncated or wrong-schema artifact; the message names the file."""
