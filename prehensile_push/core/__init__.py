"""The method core: pure Python + numpy (+ filterpy), SI units, no ROS and no I/O.

Equation numbers refer to the thesis (seeds/002, chapters 3–5); see METHOD.md.
"""
from .admittance import AdmittanceController, AdmittanceOutput, AdmittanceParams
from .estimator import (
    ContactEstimate,
    ContactEstimator,
    EstimatorParams,
    ProcessModel,
    virtual_measurement,
)
from .frames import PlanarWrench, TaskFrame, torque_at_gripping_point
from .friction import FrictionFit
from .ft_calibration import STANDARD_GRAVITY_W, FTCalibration, calibrate
from .geometry import RodState, contact_vector_from_state, height_map, state_from_contact_vector
from .grasp import GraspController, GraspOutput, GraspParams, reference_force
from .hand_map import HandMapResult, HandMode, apply_hand_map
from .planning import (
    Plan,
    PlanStep,
    Unreachable,
    p1_raises,
    plan_primitives,
    plan_single,
    slide_shortens,
)
from .primitives import (
    P12Switch,
    PivotHeightTarget,
    Primitive,
    PrimitiveParams,
    Progress,
    beyond_friction_cone,
    check_progress,
    default_params,
    friction_cone_rad,
    goal_height,
    process_model_for,
    sideways_velocity,
)
from .quaternion import (
    matrix_to_quat,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
    quat_to_matrix,
)
from .wrench_filter import WrenchLowPass, WrenchLowPassParams

__all__ = [
    "AdmittanceController", "AdmittanceOutput", "AdmittanceParams",
    "ContactEstimate", "ContactEstimator", "EstimatorParams", "ProcessModel",
    "virtual_measurement",
    "PlanarWrench", "TaskFrame", "torque_at_gripping_point",
    "FrictionFit",
    "STANDARD_GRAVITY_W", "FTCalibration", "calibrate",
    "RodState", "contact_vector_from_state", "height_map", "state_from_contact_vector",
    "GraspController", "GraspOutput", "GraspParams", "reference_force",
    "HandMapResult", "HandMode", "apply_hand_map",
    "P12Switch", "PivotHeightTarget", "Plan", "PlanStep", "Primitive", "PrimitiveParams",
    "Progress", "Unreachable", "beyond_friction_cone", "check_progress", "default_params",
    "friction_cone_rad", "goal_height", "p1_raises", "plan_primitives", "plan_single",
    "process_model_for",
    "sideways_velocity", "slide_shortens",
    "matrix_to_quat", "quat_from_axis_angle", "quat_multiply", "quat_normalize", "quat_to_matrix",
    "WrenchLowPass", "WrenchLowPassParams",
]
