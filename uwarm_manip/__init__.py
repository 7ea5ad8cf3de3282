"""uwarm_manip: dynamic manipulability of underwater robot arms (model library, compiled core).

    from . import load_arm, evaluate
    arm = load_arm('config/arms/paper_2link.yaml')
    result = evaluate(arm, q=[0.3, -0.6], qd=[0.7, 0.7])
    result.media['water'].scaled.measure

The ROS 2 node (`uwarm_manip.ros.node`) and the bag tools (`uwarm_manip.bag`) build on this; nothing
imported here touches ROS.
"""
from .description.arm import Arm, Cylinder, Joint, Link
from .description.arm_file import arm_from_dict, load_arm
from .description.errors import ArmFileError, DescriptionError, UrdfError
from .description.urdf import load_urdf_arm
from .model.compiled import CompiledModel, compiled_model
from .model.errors import ModelBuildError, ModelError, StateError
from .model.evaluation import (
                               DRAG_MODELS,
                               ELLIPSOIDS,
                               MEDIA,
                               Capability,
                               Ellipsoid,
                               Evaluation,
                               MediumEvaluation,
                               evaluate,
)

__all__ = ['Arm', 'Cylinder', 'Joint', 'Link', 'ArmFileError', 'DescriptionError', 'UrdfError',
           'arm_from_dict', 'load_arm', 'load_urdf_arm',
           'CompiledModel', 'compiled_model', 'ModelError', 'ModelBuildError', 'StateError',
           'DRAG_MODELS', 'ELLIPSOIDS', 'MEDIA', 'Capability',
           'Ellipsoid', 'Evaluation', 'MediumEvaluation', 'evaluate']
