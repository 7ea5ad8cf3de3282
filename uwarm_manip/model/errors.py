"""Errors of the model layer: one base class, a subclass per failure family (one line each)."""


class ModelError(ValueError):
    """A problem of the model or of what it was asked to evaluate."""


class ModelBuildError(ModelError):
    """An Arm the compiled core cannot take (e.g. more joints than it holds)."""


class StateError(ModelError):
    """States that cannot be evaluated: wrong shapes, NaN or infinite values, sample counts that
    do not broadcast, an unknown drag model: `<input>: <problem>`."""
