"""Errors a user can cause; the CLI prints them as one line and exits 2."""


class InputError(Exception):
    """Bad user input: a file, field or value that cannot be used. The message names it."""


class ScenarioError(InputError):
    """A scenario file that does not load or does not pass the checks."""


class ParameterError(InputError):
    """An unknown or out-of-range planner, trial or sweep parameter."""


class GenerationError(InputError):
    """Parameters a scenario family cannot meet its guarantees with (say, 16 robots on a 10 m floor)."""
