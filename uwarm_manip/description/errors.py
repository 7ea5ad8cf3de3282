"""Errors of the description layer: one base class, a subclass per failure family.

Every message is one line that names the source (file, or the parameter a description came
from), the key path (YAML) or element path (XPath, URDF) and what is wrong.
"""


class DescriptionError(ValueError):
    """A description of an arm that cannot be used (any file or string the loaders read)."""


class ArmFileError(DescriptionError):
    """A bad arm file or hydrodynamics file (YAML): `file: key.path: problem`."""


class UrdfError(DescriptionError):
    """A bad URDF or xacro description: `source: /robot/element[@name='x']: problem`."""
