"""cograsp.robot: the Meka's body (thesis 2.1.3, 2.2.2, 3.1): DH kinematics, joint-limit
profiles and the command limiter, joint control (eq. 3.2-3.3), analytic IK with J2 free and
torso reach, minimum-jerk trajectories (eq. 2.19), Cartesian moves, and the interface every
robot (simulated or real) implements. The MJCF model is written by ``model_builder``."""

from cograsp.robot.cartesian import arm_jacobian, move_tool, orientation_error
from cograsp.robot.control import (
    GRASP_TORQUE,
    HandController,
    HandMode,
    JointPID,
    PIDGains,
)
from cograsp.robot.ik import IKSolution, WholeBodyIKSolution, solve_arm, solve_with_torso
from cograsp.robot.interface import HandCommand, RobotInterface, RobotState
from cograsp.robot.kinematics import arm_frames, fk_arm, fk_chest, fk_tool_world
from cograsp.robot.limits import CommandLimiter, JointLimits, arm_limits, torso_limits
from cograsp.robot.trajectory import MinJerkTrajectory, min_jerk

__all__ = [
    "GRASP_TORQUE",
    "CommandLimiter",
    "HandCommand",
    "HandController",
    "HandMode",
    "IKSolution",
    "JointLimits",
    "JointPID",
    "MinJerkTrajectory",
    "PIDGains",
    "RobotInterface",
    "RobotState",
    "WholeBodyIKSolution",
    "arm_frames",
    "arm_jacobian",
    "arm_limits",
    "fk_arm",
    "fk_chest",
    "fk_tool_world",
    "min_jerk",
    "move_tool",
    "orientation_error",
    "solve_arm",
    "solve_with_torso",
    "torso_limits",
]
